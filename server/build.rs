//! Records the compiler's version for `graspd_build_info{rustc}`: cargo tells a build script which
//! rustc it builds with, the crate itself cannot ask.

use std::process::Command;

fn main() {
    println!("cargo:rerun-if-env-changed=RUSTC");
    let rustc = std::env::var_os("RUSTC").unwrap_or_else(|| "rustc".into());
    let version = Command::new(rustc)
        .arg("--version")
        .output()
        .ok()
        .filter(|out| out.status.success())
        .and_then(|out| String::from_utf8(out.stdout).ok())
        .map(|v| v.trim().to_owned())
        // `rustc 1.95.0 (59807616e 2026-..)` names the release; the label gets only `1.95.0`.
        .and_then(|v| v.split_whitespace().nth(1).map(str::to_owned))
        .unwrap_or_else(|| "unknown".into());
    println!("cargo:rustc-env=GRASPD_RUSTC_VERSION={version}");
}
