/* Test-only stand-in for Windows' bcryptprimitives.dll.
 *
 * Rust's standard library for x86_64-pc-windows-gnu imports ProcessPrng from
 * bcryptprimitives.dll (present since Windows 10). Debian's wine 8 ships no
 * such DLL, so every Rust DLL fails to load under it ("module not found").
 * Placed beside the test host's .exe, this DLL provides the one function,
 * implemented over RtlGenRandom (exported by advapi32 as SystemFunction036),
 * which wine has. It is never shipped in an FMU: real Windows has the DLL.
 */
#include <windows.h>

/* RtlGenRandom; ntsecapi.h declares it under this, its exported name. */
BOOLEAN WINAPI SystemFunction036(PVOID buffer, ULONG length);

/* BOOL ProcessPrng(PBYTE pbData, SIZE_T cbData): fills cbData random bytes. */
__declspec(dllexport) BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T length) {
    while (length > 0) {
        ULONG chunk = length > 0x40000000u ? 0x40000000u : (ULONG)length;
        if (!SystemFunction036(data, chunk)) {
            return FALSE;
        }
        data += chunk;
        length -= chunk;
    }
    return TRUE;
}
