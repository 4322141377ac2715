//! Writes the functional object models of the registration library as `graspd-object/1` files
//! (`door_lever.json`, `drawer_pull.json`, `kettle.json`) under `--out` (default
//! `models/objects`), from `FunctionalObject::nominal` (see `grasp_sim::scene::functional_model`).
//!
//! `cargo run -p grasp-sim --example make_object_models -- --out models/objects`; `--check`
//! compares instead of writing and exits with 1 on any difference.

use std::path::PathBuf;
use std::process::ExitCode;

use grasp_core::task::FunctionalKind;
use grasp_sim::scene::{object_model_id, object_model_json};

#[path = "common/generated.rs"]
mod generated;

fn main() -> ExitCode {
    let mut out = PathBuf::from("models/objects");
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
        let text = match object_model_json(kind) {
            Ok(text) => text,
            Err(e) => return fail(&e.to_string()),
        };
        let path = out.join(format!("{}.json", object_model_id(kind)));
        if let Err(message) = generated::write_or_check(&path, text.as_bytes(), check) {
            return fail(&message);
        }
    }
    ExitCode::SUCCESS
}

fn fail(message: &str) -> ExitCode {
    eprintln!("make_object_models: {message}");
    ExitCode::FAILURE
}
