//! Writing or checking the committed files a generator example produces (`--check`): shared by
//! make_example_scene, make_object_models, make_functional_examples and make_benchmark_set.
//! Included with `#[path]` (cargo does not build `examples/common/` as an example).

use std::path::Path;

/// Writes `bytes` to `path`, creating its directory.
pub fn write(path: &Path, bytes: &[u8]) -> Result<(), String> {
    path.parent()
        .map_or(Ok(()), std::fs::create_dir_all)
        .and_then(|()| std::fs::write(path, bytes))
        .map_err(|e| format!("cannot write {}: {e}", path.display()))
}

/// Whether the file at `path` holds exactly `bytes`.
pub fn matches(path: &Path, bytes: &[u8]) -> Result<bool, String> {
    std::fs::read(path)
        .map(|existing| existing == bytes)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))
}

/// With `check`, fails unless `path` holds `bytes`; otherwise writes them. Says which on stdout.
pub fn write_or_check(path: &Path, bytes: &[u8], check: bool) -> Result<(), String> {
    if check {
        if !matches(path, bytes)? {
            return Err(format!("{} differs from the generator", path.display()));
        }
        println!("{} is up to date", path.display());
    } else {
        write(path, bytes)?;
        println!("wrote {} ({} bytes)", path.display(), bytes.len());
    }
    Ok(())
}
