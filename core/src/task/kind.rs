//! What a grasp is for: [`TaskKind`], the request's `task.kind`, of which the three functional
//! tasks of the paper (§2.3, Fig. 9) are the [`FunctionalKind`]s.

use std::fmt;
use std::str::FromStr;

use crate::error::{Error, Result};

crate::named_enum! {
    /// The three functional tasks of the paper (§2.3, Fig. 9), each with a built-in descriptor
    /// ([`crate::task::TaskDescriptor::builtin`]) and object model
    /// ([`crate::task::FunctionalObject`]). The names are the API's `task.kind`.
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
    pub enum FunctionalKind: "functional task" {
        DoorHandle = "door_handle",
        DrawerPull = "drawer_pull",
        KettleHandle = "kettle_handle",
    }
}

/// What the grasp is for: `pick` (any stable grasp) or a task whose constraints (eq. 2.13) the
/// grasp must also meet ([`crate::task::TaskParams`], [`crate::task::resolve_task`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum TaskKind {
    Pick,
    /// A built-in functional task: its descriptor and object model come with it.
    Functional(FunctionalKind),
    /// A task given entirely by the request (force axis, frame or model).
    Custom,
}

impl TaskKind {
    /// Every kind, in the order the API lists them.
    pub const ALL: [TaskKind; 5] = [
        TaskKind::Pick,
        TaskKind::Functional(FunctionalKind::DoorHandle),
        TaskKind::Functional(FunctionalKind::KettleHandle),
        TaskKind::Functional(FunctionalKind::DrawerPull),
        TaskKind::Custom,
    ];

    /// The plain words a user types for the functional kinds (and the paper's: door, drawer,
    /// kettle), accepted as the kind they name; responses always carry the canonical name.
    pub const ALIASES: [(&'static str, FunctionalKind); 3] = [
        ("door", FunctionalKind::DoorHandle),
        ("drawer", FunctionalKind::DrawerPull),
        ("kettle", FunctionalKind::KettleHandle),
    ];

    pub fn as_str(self) -> &'static str {
        match self {
            TaskKind::Pick => "pick",
            TaskKind::Functional(kind) => kind.as_str(),
            TaskKind::Custom => "custom",
        }
    }

    /// The functional object of a built-in task (`None` for `pick` and `custom`).
    pub fn functional(self) -> Option<FunctionalKind> {
        match self {
            TaskKind::Functional(kind) => Some(kind),
            TaskKind::Pick | TaskKind::Custom => None,
        }
    }
}

impl From<FunctionalKind> for TaskKind {
    fn from(kind: FunctionalKind) -> Self {
        TaskKind::Functional(kind)
    }
}

impl fmt::Display for TaskKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for TaskKind {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        let canonical = TaskKind::ALL.into_iter().find(|t| t.as_str() == s);
        let alias = || {
            TaskKind::ALIASES
                .into_iter()
                .find_map(|(word, kind)| (word == s).then_some(TaskKind::Functional(kind)))
        };
        canonical.or_else(alias).ok_or_else(|| Error::Unknown {
            what: "task",
            name: s.to_owned(),
            expected: TaskKind::ALL.map(TaskKind::as_str).join(", "),
            field: None,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plain_task_words_name_the_functional_kinds() {
        let parse = |s: &str| s.parse::<TaskKind>().unwrap().functional();
        assert_eq!(parse("door"), Some(FunctionalKind::DoorHandle));
        assert_eq!(parse("drawer"), Some(FunctionalKind::DrawerPull));
        assert_eq!(parse("kettle"), Some(FunctionalKind::KettleHandle));
        // An alias is input only: the kind still prints its canonical name.
        assert_eq!(
            TaskKind::from(TaskKind::ALIASES[0].1).as_str(),
            "door_handle"
        );
        assert!("Door".parse::<TaskKind>().is_err());
    }

    #[test]
    fn task_names_round_trip_and_unknown_names_list_the_choices() {
        for t in TaskKind::ALL {
            assert_eq!(t.as_str().parse::<TaskKind>().unwrap(), t);
        }
        for kind in FunctionalKind::ALL {
            assert!(TaskKind::ALL.contains(&TaskKind::from(kind)));
        }
        let err = "open_sesame".parse::<TaskKind>().unwrap_err();
        let msg = err.to_string();
        assert!(
            msg.contains("open_sesame") && msg.contains("door_handle"),
            "{msg}"
        );
    }
}
