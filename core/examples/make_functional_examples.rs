//! Writes the functional example scenes shipped in `examples/functional/`: per task
//! (`door_handle`, `drawer_pull`, `kettle_handle`) the cloud `<task>.ply`, the scene ground truth
//! `<task>.json` and the task truth `<task>.task.json` (true object pose, task frame and part
//! labels), all in the camera frame; the recipe is `grasp_core::scene::functional_example`.
//!
//! `cargo run -p grasp-core --example make_functional_examples --release -- --out
//! examples/functional` regenerates them bit for bit; `--check` compares instead of writing and
//! exits with 1 on any difference.

use std::path::PathBuf;
use std::process::ExitCode;

use grasp_core::scene::{FunctionalKind, build_example};

fn main() -> ExitCode {
    let mut out = PathBuf::from("examples/functional");
    let mut check = false;
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--out" => match args.next() {
                Some(dir) => out = PathBuf::from(dir),
                None => return fail("--out needs a directory"),
            },
            "--check" => check = true,
            other => {
                return fail(&format!(
                    "unknown argument `{other}` (use --out DIR, --check)"
                ));
            }
        }
    }
    for kind in FunctionalKind::ALL {
        let files = match build_example(kind) {
            Ok(files) => files,
            Err(e) => return fail(&e.to_string()),
        };
        for (name, n) in &files.summary {
            println!("{:<14} {:<28} {n:>6} points", kind.as_str(), name);
        }
        let name = kind.as_str();
        let outputs = [
            (format!("{name}.ply"), files.ply),
            (format!("{name}.json"), files.scene_json.into_bytes()),
            (format!("{name}.task.json"), files.truth_json.into_bytes()),
        ];
        for (file, bytes) in &outputs {
            let path = out.join(file);
            if check {
                match std::fs::read(&path) {
                    Ok(existing) if existing == *bytes => {
                        println!("{} is up to date", path.display());
                    }
                    Ok(_) => {
                        return fail(&format!("{} differs from the generator", path.display()));
                    }
                    Err(e) => return fail(&format!("cannot read {}: {e}", path.display())),
                }
            } else {
                if let Err(e) =
                    std::fs::create_dir_all(&out).and_then(|()| std::fs::write(&path, bytes))
                {
                    return fail(&format!("cannot write {}: {e}", path.display()));
                }
                println!("wrote {} ({} bytes)", path.display(), bytes.len());
            }
        }
    }
    ExitCode::SUCCESS
}

fn fail(message: &str) -> ExitCode {
    eprintln!("make_functional_examples: {message}");
    ExitCode::FAILURE
}
