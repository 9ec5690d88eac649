//! `hcpdem check SCENE…`: the twin check of scene files — each run with both oracles and their
//! difference judged against the stated tolerance (a box scene: [`lab::twin_check`]; an IDT
//! scene: [`lab::idt_twin`] at its `check.rates_mm_per_s`). Grading another code's results file
//! is a different job: [`crate::cases::grade_files`].

use std::path::Path;

use crate::error::{Error, Result};
use crate::lab;
use crate::report;
use crate::scene::AnyScene;

/// The twin check of one scene file.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneCheck {
    /// The scene file, as given.
    pub scene: String,
    /// Both oracles within tolerance (false on an error).
    pub pass: bool,
    /// The check as JSON (a [`lab::TwinCheck`] or [`lab::IdtTwin`]; on an error
    /// `{scene, error, pass: false}`).
    pub json: serde_json::Value,
    /// The check as text (`SCENE: ERROR …` on an error).
    pub text: String,
}

/// The twin check of every scene of `paths`, in order; every scene is checked and reported,
/// whatever happened to the others (an error is a failed check of that scene, not an `Err`).
pub fn check_scenes(paths: &[&Path]) -> Vec<SceneCheck> {
    paths
        .iter()
        .map(|path| {
            check_scene(path).unwrap_or_else(|e| SceneCheck {
                scene: path.display().to_string(),
                pass: false,
                json: serde_json::json!({ "scene": path.display().to_string(), "error": e.to_string(), "pass": false }),
                text: format!("{}: ERROR {e}\n", path.display()),
            })
        })
        .collect()
}

/// The twin check of the scene file `path` (an error: the scene could not be read or run).
pub fn check_scene(path: &Path) -> Result<SceneCheck> {
    let to_json = |v: serde_json::Result<serde_json::Value>| v.map_err(|e| Error::Invalid(format!("JSON: {e}")));
    let scene = path.display().to_string();
    match AnyScene::from_file(path)? {
        AnyScene::Box(s) => {
            let c = lab::twin_check(&s)?;
            Ok(SceneCheck {
                scene,
                pass: c.pass,
                json: to_json(serde_json::to_value(&c))?,
                text: report::twin_check_text(&c),
            })
        }
        AnyScene::Idt(s) => {
            let test = lab::IdtTest::from_scene(&s)?;
            let setup = test.setup(|_| {})?;
            let rates = &s.check.rates_mm_per_s;
            let words: Vec<(String, String)> = (0..rates.len())
                .map(|k| (format!("rates_mm_per_s[{k}]"), format!("check.rates_mm_per_s (value {})", k + 1)))
                .chain([("strength_scale".to_string(), "check.strength_scale".to_string())])
                .collect();
            let words: Vec<(&str, &str)> = words.iter().map(|(a, b)| (a.as_str(), b.as_str())).collect();
            let t = lab::idt_twin(&test, &setup, rates, s.check.strength_scale).map_err(|e| e.renamed(&words))?;
            Ok(SceneCheck {
                scene,
                pass: t.pass,
                json: to_json(serde_json::to_value(&t))?,
                text: report::idt_twin_text(&t),
            })
        }
    }
}
