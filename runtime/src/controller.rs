//! The [`Controller`] trait: one tick from a [`State`] to an [`Action`], with the explanation.

use crate::{Action, State};

/// One rule that fired: the TRP (by index, see [`Controller::trp_name`]) and the rule's index
/// in that TRP's rule list (0-based, a `goal` rule counts as rule 0).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Firing {
    pub trp: u32,
    pub rule: u32,
}

/// The answer of one tick: the primitive action to take and the chain of rules that fired, from
/// the top TRP down the hierarchy to the TRP that produced the primitive.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Decision {
    pub action: Action,
    pub chain: Vec<Firing>,
    /// No rule applied somewhere down the chain; `action` is then [`Action::Stop`].
    pub no_rule: bool,
}

/// Anything that can drive the robot: the interpreter, generated Rust code, a demonstrator.
pub trait Controller {
    /// Decide the action for this tick.
    fn tick(&mut self, state: &State) -> Decision;

    /// The name of the TRP with index `trp`, as used in [`Firing`].
    fn trp_name(&self, trp: u32) -> &str;

    /// Forget any state kept between ticks (TRPs keep none; demonstrators may).
    fn reset(&mut self) {}
}
