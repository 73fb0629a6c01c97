//! Target platforms of an FMU binary: directory under `binaries/` and file names.

use crate::error::{BundleError, Result};

/// An FMI 2.0 platform. [`Platform::Linux64`] and [`Platform::Win64`] are
/// implemented (win64 is cross-compiled from Linux with mingw-w64);
/// darwin64 is named so that its file layout is in one place.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Platform {
    /// 64-bit Linux: `binaries/linux64/<id>.so`, cargo builds `lib<name>.so`.
    Linux64,
    /// 64-bit Windows: `binaries/win64/<id>.dll`, cargo builds `<name>.dll`.
    Win64,
    /// 64-bit macOS: `binaries/darwin64/<id>.dylib`, cargo builds `lib<name>.dylib`.
    Darwin64,
}

impl Platform {
    /// The platform of the running host, if bundling for it is implemented.
    pub fn host() -> Result<Self> {
        let platform = match (std::env::consts::OS, cfg!(target_pointer_width = "64")) {
            ("linux", true) => Self::Linux64,
            ("windows", true) => Self::Win64,
            ("macos", true) => Self::Darwin64,
            (os, _) => {
                return Err(BundleError::Platform(format!(
                    "no FMI 2.0 platform for host {os}-{}",
                    std::env::consts::ARCH
                )));
            }
        };
        platform.ensure_implemented()?;
        Ok(platform)
    }

    /// Errors unless bundling for this platform is implemented.
    pub fn ensure_implemented(self) -> Result<()> {
        match self {
            Self::Linux64 | Self::Win64 => Ok(()),
            other => Err(BundleError::Platform(format!(
                "bundling for {} is not implemented yet (only linux64 and win64)",
                other.binaries_dir()
            ))),
        }
    }

    /// The Rust target triple cargo builds this platform's binaries for.
    pub fn rust_target(self) -> &'static str {
        match self {
            Self::Linux64 => "x86_64-unknown-linux-gnu",
            Self::Win64 => "x86_64-pc-windows-gnu",
            Self::Darwin64 => "x86_64-apple-darwin",
        }
    }

    /// Whether binaries for this platform can be loaded by the running
    /// process (the bundler reads the model description from such a build).
    pub fn is_host(self) -> bool {
        Self::host().is_ok_and(|h| h == self)
    }

    /// The directory name under `binaries/`.
    pub fn binaries_dir(self) -> &'static str {
        match self {
            Self::Linux64 => "linux64",
            Self::Win64 => "win64",
            Self::Darwin64 => "darwin64",
        }
    }

    /// The shared-library extension without the dot.
    pub fn extension(self) -> &'static str {
        match self {
            Self::Linux64 => "so",
            Self::Win64 => "dll",
            Self::Darwin64 => "dylib",
        }
    }

    /// The file cargo writes for a cdylib whose lib name is `lib_name`.
    pub fn cargo_library_file(self, lib_name: &str) -> String {
        match self {
            Self::Win64 => format!("{lib_name}.dll"),
            other => format!("lib{lib_name}.{}", other.extension()),
        }
    }

    /// The archive path of the FMU binary: `binaries/<dir>/<id>.<ext>`.
    pub fn fmu_binary_entry(self, model_identifier: &str) -> String {
        format!(
            "binaries/{}/{model_identifier}.{}",
            self.binaries_dir(),
            self.extension()
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_names_per_platform() {
        assert_eq!(
            Platform::Linux64.cargo_library_file("wheel_rig"),
            "libwheel_rig.so"
        );
        assert_eq!(
            Platform::Win64.cargo_library_file("wheel_rig"),
            "wheel_rig.dll"
        );
        assert_eq!(
            Platform::Darwin64.cargo_library_file("wheel_rig"),
            "libwheel_rig.dylib"
        );
        assert_eq!(
            Platform::Linux64.fmu_binary_entry("wheel_rig"),
            "binaries/linux64/wheel_rig.so"
        );
        assert_eq!(
            Platform::Win64.fmu_binary_entry("r"),
            "binaries/win64/r.dll"
        );
        assert_eq!(
            Platform::Darwin64.fmu_binary_entry("r"),
            "binaries/darwin64/r.dylib"
        );
    }

    #[test]
    fn linux64_and_win64_are_implemented() {
        assert!(Platform::Linux64.ensure_implemented().is_ok());
        assert!(Platform::Win64.ensure_implemented().is_ok());
        let err = Platform::Darwin64
            .ensure_implemented()
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("darwin64") && err.contains("not implemented"),
            "{err}"
        );
        assert_eq!(Platform::Win64.rust_target(), "x86_64-pc-windows-gnu");
        if cfg!(all(target_os = "linux", target_pointer_width = "64")) {
            assert_eq!(Platform::host().unwrap(), Platform::Linux64);
            assert!(Platform::Linux64.is_host() && !Platform::Win64.is_host());
        }
    }
}
