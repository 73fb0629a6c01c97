//! A minimal reader of 64-bit Windows (PE32+) DLL headers: the machine, the
//! DLL flag and the names of the export table. The bundler cannot load a
//! Windows DLL on Linux, so it checks the exports by reading the file.
//!
//! Layout (Microsoft PE/COFF specification): the DOS header's `e_lfanew`
//! (offset 0x3c) points to `PE\0\0`, then the 20-byte COFF header, the
//! optional header (magic 0x20b for PE32+, data directories from offset 112,
//! the first one the export table), then the section table (40 bytes per
//! section) that maps relative virtual addresses (RVAs) to file offsets.

/// `IMAGE_FILE_MACHINE_AMD64`.
pub const MACHINE_X86_64: u16 = 0x8664;
const IMAGE_FILE_DLL: u16 = 0x2000;
const PE32_PLUS_MAGIC: u16 = 0x20b;

/// What the bundler needs to know about a DLL.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PeInfo {
    /// The COFF machine field ([`MACHINE_X86_64`] for win64).
    pub machine: u16,
    /// The COFF characteristics have `IMAGE_FILE_DLL`.
    pub is_dll: bool,
    /// The names of the export table, in table order (sorted by the linker).
    pub exports: Vec<String>,
}

struct Section {
    virtual_address: u32,
    virtual_size: u32,
    raw_size: u32,
    raw_pointer: u32,
}

fn u16_at(b: &[u8], off: usize) -> Result<u16, String> {
    b.get(off..off + 2)
        .map(|s| u16::from_le_bytes([s[0], s[1]]))
        .ok_or_else(|| format!("truncated at offset {off:#x} (file is {} bytes)", b.len()))
}

fn u32_at(b: &[u8], off: usize) -> Result<u32, String> {
    b.get(off..off + 4)
        .map(|s| u32::from_le_bytes([s[0], s[1], s[2], s[3]]))
        .ok_or_else(|| format!("truncated at offset {off:#x} (file is {} bytes)", b.len()))
}

fn rva_to_offset(sections: &[Section], rva: u32) -> Result<usize, String> {
    sections
        .iter()
        .find(|s| {
            let span = s.virtual_size.max(s.raw_size);
            rva >= s.virtual_address && rva - s.virtual_address < span
        })
        .and_then(|s| {
            let delta = rva - s.virtual_address;
            (delta < s.raw_size).then(|| s.raw_pointer as usize + delta as usize)
        })
        .ok_or_else(|| format!("RVA {rva:#x} lies in no section's file data"))
}

fn c_string_at(b: &[u8], off: usize) -> Result<String, String> {
    let tail = b
        .get(off..)
        .ok_or_else(|| format!("string offset {off:#x} is past the end of the file"))?;
    let len = tail
        .iter()
        .position(|&c| c == 0)
        .ok_or_else(|| format!("unterminated string at offset {off:#x}"))?;
    String::from_utf8(tail[..len].to_vec())
        .map_err(|_| format!("export name at offset {off:#x} is not UTF-8"))
}

/// Parses a PE32+ image. Errors name what is malformed and where.
pub fn read_pe(b: &[u8]) -> Result<PeInfo, String> {
    if b.get(0..2) != Some(b"MZ") {
        return Err("not a PE file (no MZ signature)".to_owned());
    }
    let pe = u32_at(b, 0x3c)? as usize;
    if b.get(pe..pe + 4) != Some(b"PE\0\0") {
        return Err(format!("no PE signature at offset {pe:#x}"));
    }
    let coff = pe + 4;
    let machine = u16_at(b, coff)?;
    let n_sections = u16_at(b, coff + 2)? as usize;
    let opt_size = u16_at(b, coff + 16)? as usize;
    let characteristics = u16_at(b, coff + 18)?;
    let opt = coff + 20;
    let magic = u16_at(b, opt)?;
    if magic != PE32_PLUS_MAGIC {
        return Err(format!(
            "optional header magic is {magic:#x}, not {PE32_PLUS_MAGIC:#x} (PE32+, 64-bit)"
        ));
    }
    let n_dirs = u32_at(b, opt + 108)?;
    let sections = (0..n_sections)
        .map(|i| {
            let s = opt + opt_size + 40 * i;
            Ok(Section {
                virtual_size: u32_at(b, s + 8)?,
                virtual_address: u32_at(b, s + 12)?,
                raw_size: u32_at(b, s + 16)?,
                raw_pointer: u32_at(b, s + 20)?,
            })
        })
        .collect::<Result<Vec<_>, String>>()?;
    let mut exports = Vec::new();
    let (export_rva, export_size) = if n_dirs > 0 {
        (u32_at(b, opt + 112)?, u32_at(b, opt + 116)?)
    } else {
        (0, 0)
    };
    if export_rva != 0 && export_size != 0 {
        let dir = rva_to_offset(&sections, export_rva)?;
        let n_names = u32_at(b, dir + 24)? as usize;
        let names = rva_to_offset(&sections, u32_at(b, dir + 32)?)?;
        for i in 0..n_names {
            let name_rva = u32_at(b, names + 4 * i)?;
            exports.push(c_string_at(b, rva_to_offset(&sections, name_rva)?)?);
        }
    }
    Ok(PeInfo {
        machine,
        is_dll: characteristics & IMAGE_FILE_DLL != 0,
        exports,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A hand-made PE32+ DLL: one section at RVA 0x1000 (file offset 0x200)
    /// holding an export directory with the names "alpha" and "beta".
    fn tiny_dll() -> Vec<u8> {
        let mut b = vec![0u8; 0x400];
        b[0..2].copy_from_slice(b"MZ");
        b[0x3c..0x40].copy_from_slice(&0x80u32.to_le_bytes());
        b[0x80..0x84].copy_from_slice(b"PE\0\0");
        let coff = 0x84;
        b[coff..coff + 2].copy_from_slice(&MACHINE_X86_64.to_le_bytes());
        b[coff + 2..coff + 4].copy_from_slice(&1u16.to_le_bytes());
        b[coff + 16..coff + 18].copy_from_slice(&240u16.to_le_bytes());
        b[coff + 18..coff + 20].copy_from_slice(&(IMAGE_FILE_DLL | 0x22).to_le_bytes());
        let opt = coff + 20;
        b[opt..opt + 2].copy_from_slice(&PE32_PLUS_MAGIC.to_le_bytes());
        b[opt + 108..opt + 112].copy_from_slice(&16u32.to_le_bytes());
        b[opt + 112..opt + 116].copy_from_slice(&0x1000u32.to_le_bytes());
        b[opt + 116..opt + 120].copy_from_slice(&0x100u32.to_le_bytes());
        let sec = opt + 240;
        b[sec..sec + 8].copy_from_slice(b".edata\0\0");
        for (off, v) in [(8, 0x200u32), (12, 0x1000), (16, 0x200), (20, 0x200)] {
            b[sec + off..sec + off + 4].copy_from_slice(&v.to_le_bytes());
        }
        // Export directory at file 0x200 (RVA 0x1000): 2 names, name table
        // at RVA 0x1040, the strings at RVA 0x1060 and 0x1066.
        b[0x200 + 24..0x200 + 28].copy_from_slice(&2u32.to_le_bytes());
        b[0x200 + 32..0x200 + 36].copy_from_slice(&0x1040u32.to_le_bytes());
        b[0x240..0x244].copy_from_slice(&0x1060u32.to_le_bytes());
        b[0x244..0x248].copy_from_slice(&0x1066u32.to_le_bytes());
        b[0x260..0x266].copy_from_slice(b"alpha\0");
        b[0x266..0x26b].copy_from_slice(b"beta\0");
        b
    }

    #[test]
    fn reads_machine_dll_flag_and_export_names() {
        let info = read_pe(&tiny_dll()).unwrap();
        assert_eq!(info.machine, MACHINE_X86_64);
        assert!(info.is_dll);
        assert_eq!(info.exports, ["alpha", "beta"]);
    }

    #[test]
    fn malformed_files_are_refused_with_the_reason() {
        assert!(read_pe(b"\x7fELF").unwrap_err().contains("MZ"));
        let mut b = tiny_dll();
        b[0x80] = b'X';
        assert!(read_pe(&b).unwrap_err().contains("PE signature"));
        let mut b = tiny_dll();
        b[0x84 + 20] = 0x0b;
        b[0x84 + 21] = 0x01;
        assert!(read_pe(&b).unwrap_err().contains("PE32+"), "32-bit magic");
        let b = tiny_dll();
        assert!(read_pe(&b[..0x230]).unwrap_err().contains("truncated"));
        let mut b = tiny_dll();
        b[0x240..0x244].copy_from_slice(&0x9000u32.to_le_bytes());
        assert!(read_pe(&b).unwrap_err().contains("RVA 0x9000"));
    }
}
