//! The [`Controller`] trait: one tick from a [`State`] to an [`Action`], with the explanation.
//!
//! A tick can be allocation-free: [`Controller::tick_into`] fills a [`Decision`] the caller owns
//! and reuses, whose chain was sized once (for the interpreter, from the program's static
//! delegation depth), so steady-state ticks of a control loop allocate nothing.

use crate::{Action, State};
use alloc::vec::Vec;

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
    /// Filled afresh by every tick; its capacity is kept, so a reused `Decision` whose chain
    /// has room for the deepest delegation ([`Decision::with_chain_capacity`]) never grows.
    pub chain: Vec<Firing>,
    /// No rule applied somewhere down the chain; `action` is then [`Action::Stop`].
    pub no_rule: bool,
}

impl Decision {
    /// An empty decision whose chain holds `depth` firings without growing.
    pub fn with_chain_capacity(depth: usize) -> Self {
        Decision {
            action: Action::default(),
            chain: Vec::with_capacity(depth),
            no_rule: false,
        }
    }

    /// Overwrite with `action` and a chain of one firing (for controllers without a hierarchy),
    /// reusing the chain's buffer.
    pub fn set_single(&mut self, action: Action, firing: Firing) {
        self.action = action;
        self.chain.clear();
        self.chain.push(firing);
        self.no_rule = false;
    }
}

/// Anything that can drive the robot: the interpreter, generated Rust code, a demonstrator.
pub trait Controller {
    /// Decide the action for this tick, as a new [`Decision`].
    fn tick(&mut self, state: &State) -> Decision;

    /// Decide the action for this tick into `out`, overwriting all of it. Control loops call
    /// this with one `Decision` reused across ticks; a controller that can decide without
    /// allocating overrides it (the default calls [`Controller::tick`]).
    fn tick_into(&mut self, state: &State, out: &mut Decision) {
        *out = self.tick(state);
    }

    /// A decision to pass to [`Controller::tick_into`], with room for this controller's longest
    /// chain (the default has none reserved).
    fn new_decision(&self) -> Decision {
        Decision::default()
    }

    /// The name of the TRP with index `trp`, as used in [`Firing`].
    fn trp_name(&self, trp: u32) -> &str;

    /// Forget any state kept between ticks (TRPs keep none; demonstrators may).
    fn reset(&mut self) {}
}
