//! Writes the functional object models of the registration library as `graspd-object/1` files
//! (`door_lever.json`, `drawer_pull.json`, `kettle.json`) under `--out` (default
//! `models/objects`), from `FunctionalObject::nominal` (see `grasp_core::scene::functional_model`).
//!
//! `cargo run -p grasp-core --example make_object_models -- --out models/objects`; `--check`
//! compares instead of writing and exits with 1 on any difference.

use std::path::PathBuf;
use std::process::ExitCode;

use grasp_core::scene::{FunctionalKind, object_model_id, object_model_json};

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
        if check {
            match std::fs::read_to_string(&path) {
                Ok(existing) if existing == text => println!("{} is up to date", path.display()),
                Ok(_) => return fail(&format!("{} differs from the generator", path.display())),
                Err(e) => return fail(&format!("cannot read {}: {e}", path.display())),
            }
        } else {
            if let Err(e) =
                std::fs::create_dir_all(&out).and_then(|()| std::fs::write(&path, &text))
            {
                return fail(&format!("cannot write {}: {e}", path.display()));
            }
            println!("wrote {} ({} bytes)", path.display(), text.len());
        }
    }
    ExitCode::SUCCESS
}

fn fail(message: &str) -> ExitCode {
    eprintln!("make_object_models: {message}");
    ExitCode::FAILURE
}
