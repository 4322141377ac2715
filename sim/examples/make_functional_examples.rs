//! Writes the functional example scenes shipped in `examples/functional/`: per task
//! (`door_handle`, `drawer_pull`, `kettle_handle`) the cloud `<task>.ply`, the scene ground truth
//! `<task>.json` and the task truth `<task>.task.json` (true object pose, task frame and part
//! labels), all in the camera frame; the recipe is `grasp_sim::scene::functional_example`.
//!
//! `cargo run -p grasp-sim --example make_functional_examples --release -- --out
//! examples/functional` regenerates them bit for bit; `--check` compares instead of writing and
//! exits with 1 on any difference.

use std::path::PathBuf;
use std::process::ExitCode;

use grasp_core::task::FunctionalKind;
use grasp_sim::scene::build_example;

#[path = "common/generated.rs"]
mod generated;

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
            if let Err(message) = generated::write_or_check(&out.join(file), bytes, check) {
                return fail(&message);
            }
        }
    }
    ExitCode::SUCCESS
}

fn fail(message: &str) -> ExitCode {
    eprintln!("make_functional_examples: {message}");
    ExitCode::FAILURE
}
