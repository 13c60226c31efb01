//! `gui --script`: steps `frame=N:key=value,…` parsed once into typed commands, checked whole
//! before the window opens, then applied by the window at their frames.

use super::state::{AppState, ExportRequest, StateError};
use gearscope_core::params::ParamError;

/// One command of a script step.
#[derive(Debug, Clone, PartialEq)]
pub enum ScriptCommand {
    /// `sweep=start`: start the background sweep of the sweep settings as they stand.
    StartSweep,
    /// `map=start`: start the background regime map (ω × b, three levels).
    StartMap,
    /// `sim=pause` / `sim=play`.
    Pause,
    Play,
    /// `export=WHAT`: write an export, as its button would.
    Export(ExportRequest),
    /// Any other `key=value` (a `--set` key, `omega=`, `method=`, `sweep.*`, `export.*`, …),
    /// applied with [`AppState::apply_assignment`].
    Assign(String),
}

impl ScriptCommand {
    /// The command of one `key=value` item.
    pub fn parse(item: &str) -> Result<ScriptCommand, StateError> {
        let item = item.trim();
        let (key, value) = item.split_once('=').ok_or_else(|| StateError::OutOfRange {
            name: item.into(),
            value: String::new(),
            allowed: "key=value".into(),
        })?;
        Ok(match (key.trim(), value.trim()) {
            ("sweep", "start") => ScriptCommand::StartSweep,
            ("map", "start") => ScriptCommand::StartMap,
            ("sim", "pause") => ScriptCommand::Pause,
            ("sim", "play") => ScriptCommand::Play,
            ("sim", other) | ("sweep", other) | ("map", other) => {
                return Err(StateError::OutOfRange {
                    name: key.trim().into(),
                    value: other.into(),
                    allowed: if key.trim() == "sim" {
                        "pause or play".into()
                    } else {
                        "start".into()
                    },
                })
            }
            ("export", what) => ScriptCommand::Export(ExportRequest::parse(what)?),
            _ => ScriptCommand::Assign(item.into()),
        })
    }
}

/// A scripted change: at frame `frame`, run `commands` in order.
#[derive(Debug, Clone, PartialEq)]
pub struct ScriptStep {
    pub frame: u64,
    pub commands: Vec<ScriptCommand>,
    /// The items as written, for messages.
    pub items: Vec<String>,
}

/// Parses `frame=N:key=value[,key=value…]`, e.g. `frame=30:mesh.b=3e-5,omega=3000`.
pub fn parse_script(text: &str) -> Result<ScriptStep, StateError> {
    let bad = |reason: &str| {
        StateError::from(ParamError::BadOverride {
            text: text.into(),
            reason: reason.into(),
        })
    };
    let (head, rest) = text
        .split_once(':')
        .ok_or_else(|| bad("expected frame=N:key=value, e.g. frame=30:mesh.b=3e-5"))?;
    let n = head
        .trim()
        .strip_prefix("frame=")
        .ok_or_else(|| bad("the script must start with frame=N"))?;
    let frame: u64 = n
        .trim()
        .parse()
        .map_err(|_| bad("frame=N needs a whole frame number"))?;
    let items: Vec<String> = rest
        .split(',')
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
        .collect();
    if items.is_empty() || items.iter().any(|a| !a.contains('=')) {
        return Err(bad("expected key=value assignments after the colon"));
    }
    let commands = items
        .iter()
        .map(|i| ScriptCommand::parse(i).map_err(|e| bad(&e.to_string())))
        .collect::<Result<_, _>>()?;
    Ok(ScriptStep {
        frame,
        commands,
        items,
    })
}

/// Checks a whole script before the window opens, by applying its assignments in frame order
/// to a copy of `state`: a misspelt key or an out-of-range value is an error up front, not a
/// message in a window nobody watches.
pub fn check_script(state: &AppState, steps: &[ScriptStep]) -> Result<(), StateError> {
    let mut trial = state.clone();
    let mut ordered: Vec<&ScriptStep> = steps.iter().collect();
    ordered.sort_by_key(|s| s.frame);
    for step in ordered {
        for (command, item) in step.commands.iter().zip(&step.items) {
            let outcome = match command {
                // The sweep settings as they stand at that frame.
                ScriptCommand::StartSweep => trial.check_sweep(),
                ScriptCommand::Pause
                | ScriptCommand::Play
                | ScriptCommand::Export(_)
                | ScriptCommand::StartMap => Ok(()),
                ScriptCommand::Assign(a) => trial.apply_assignment(a),
            };
            outcome.map_err(|e| {
                let reason = match e {
                    StateError::Param(ParamError::BadOverride { reason, .. }) => reason,
                    e => e.to_string(),
                };
                StateError::Param(ParamError::BadOverride {
                    text: format!("frame={}:{item}", step.frame),
                    reason,
                })
            })?;
        }
    }
    Ok(())
}
