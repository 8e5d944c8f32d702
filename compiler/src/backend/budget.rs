//! A static bound on the steps one tick takes, as a polynomial in the number of landmarks.
//!
//! The interpreter counts one step per op it runs and gives up past `MAX_STEPS`; the generated
//! code counts the same steps so that both give up on the same states. When a tick cannot reach
//! the budget, counting is wasted work: [`tick_bound`] gives, for a TRP ticked on the state, a
//! polynomial `b(n)` with `steps <= b(n)` on every state of `n` landmarks, and `decide` runs a
//! copy of the code that counts nothing when `b(n) <= MAX_STEPS` (the outcome is then the same:
//! no budget fault is possible, and nothing else reads the count).
//!
//! The bound follows the interpreter's evaluation: a sequence of ops runs each op once per
//! arrival, a `landmark(S, L)` generator runs the rest of its sequence once per landmark, a
//! predicate call once per solution of its clauses; a `not` runs its inside, a concept or TRP
//! evaluated in place all its rules, a TRP's tick all its rules' conditions and then at most one
//! delegation; a shared subterm is computed at most once per tick, so each reachable slot's
//! computation is added once. Coefficients saturate; past [`MAX_DEGREE`], or on a cycle in the
//! calls (which the checker rejects), there is no bound and the tick always counts.

use crate::ir::{ActionTarget, Cond, MemoCall, Op, Program, RuleKind, TrpId};

/// The highest power of `n` a bound may have (nested generators and predicates multiply).
pub const MAX_DEGREE: usize = 6;

/// A polynomial in `n` with saturating non-negative coefficients, lowest power first.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Poly(pub Vec<u64>);

impl Poly {
    fn constant(c: u64) -> Poly {
        Poly(vec![c])
    }

    /// `n`, the number of landmarks.
    fn n() -> Poly {
        Poly(vec![0, 1])
    }

    fn add(&self, other: &Poly) -> Poly {
        let len = self.0.len().max(other.0.len());
        Poly(
            (0..len)
                .map(|i| {
                    let a = self.0.get(i).copied().unwrap_or(0);
                    let b = other.0.get(i).copied().unwrap_or(0);
                    a.saturating_add(b)
                })
                .collect(),
        )
    }

    /// The product, or `None` past [`MAX_DEGREE`].
    fn mul(&self, other: &Poly) -> Option<Poly> {
        if self.0.is_empty() || other.0.is_empty() {
            return Some(Poly::default());
        }
        let len = self.0.len() + other.0.len() - 1;
        if len > MAX_DEGREE + 1 {
            return None;
        }
        let mut out = vec![0u64; len];
        for (i, a) in self.0.iter().enumerate() {
            for (j, b) in other.0.iter().enumerate() {
                if let Some(slot) = out.get_mut(i + j) {
                    *slot = slot.saturating_add(a.saturating_mul(*b));
                }
            }
        }
        Some(Poly(out))
    }

    /// The larger of the two at every `n >= 0` (coefficient-wise maximum: an upper bound of both).
    fn max(&self, other: &Poly) -> Poly {
        let len = self.0.len().max(other.0.len());
        Poly(
            (0..len)
                .map(|i| {
                    let a = self.0.get(i).copied().unwrap_or(0);
                    let b = other.0.get(i).copied().unwrap_or(0);
                    a.max(b)
                })
                .collect(),
        )
    }

    /// The value at `n`, saturating (as the generated `fits` computes it).
    pub fn eval(&self, n: u64) -> u64 {
        self.0
            .iter()
            .rev()
            .fold(0u64, |acc, &c| acc.saturating_mul(n).saturating_add(c))
    }
}

/// What a sequence of ops costs per arrival at its start: the most steps it runs itself
/// (insides included, the continuation after it excluded) and the most solutions it hands on.
#[derive(Debug, Clone)]
struct SeqCost {
    steps: Poly,
    sols: Poly,
}

/// Where the walk is in each definition, to find cycles and reuse results.
#[derive(Clone)]
enum Mark<T> {
    Unseen,
    Busy,
    Done(Option<T>),
}

struct Bounds<'p> {
    p: &'p Program,
    trps: Vec<Mark<Poly>>,
    concepts: Vec<Mark<Poly>>,
    preds: Vec<Mark<(Poly, Poly)>>,
}

impl<'p> Bounds<'p> {
    fn new(p: &'p Program) -> Self {
        Bounds {
            p,
            trps: vec![Mark::Unseen; p.trps.len()],
            concepts: vec![Mark::Unseen; p.concepts.len()],
            preds: vec![Mark::Unseen; p.preds.len()],
        }
    }

    /// The most steps of one run of TRP `i`: every rule's condition, then one delegation.
    fn trp(&mut self, i: usize) -> Option<Poly> {
        match self.trps.get(i)? {
            Mark::Done(b) => return b.clone(),
            Mark::Busy => return None,
            Mark::Unseen => {}
        }
        *self.trps.get_mut(i)? = Mark::Busy;
        let p = self.p;
        let result = (|| {
            let t = p.trps.get(i)?;
            let mut conds = Poly::default();
            let mut delegation = Poly::default();
            for r in &t.rules {
                conds = conds.add(&self.cond(&r.cond)?);
                if let RuleKind::Action(ActionTarget::Trp { trp, .. }) = &r.kind {
                    delegation = delegation.max(&self.trp(trp.0 as usize)?);
                }
            }
            Some(conds.add(&delegation))
        })();
        *self.trps.get_mut(i)? = Mark::Done(result.clone());
        result
    }

    /// The most steps of one evaluation of concept `i`: every rule's condition.
    fn concept(&mut self, i: usize) -> Option<Poly> {
        match self.concepts.get(i)? {
            Mark::Done(b) => return b.clone(),
            Mark::Busy => return None,
            Mark::Unseen => {}
        }
        *self.concepts.get_mut(i)? = Mark::Busy;
        let p = self.p;
        let result = (|| {
            let c = p.concepts.get(i)?;
            let mut steps = Poly::default();
            for r in &c.rules {
                steps = steps.add(&self.cond(&r.cond)?);
            }
            Some(steps)
        })();
        *self.concepts.get_mut(i)? = Mark::Done(result.clone());
        result
    }

    /// The most steps of one call of predicate `i` (its clauses' bodies, continuation
    /// excluded) and the most solutions it hands on.
    fn pred(&mut self, i: usize) -> Option<(Poly, Poly)> {
        match self.preds.get(i)? {
            Mark::Done(b) => return b.clone(),
            Mark::Busy => return None,
            Mark::Unseen => {}
        }
        *self.preds.get_mut(i)? = Mark::Busy;
        let p = self.p;
        let result = (|| {
            let d = p.preds.get(i)?;
            let (mut steps, mut sols) = (Poly::default(), Poly::default());
            for c in &d.clauses {
                let cost = self.seq(&c.body.ops)?;
                steps = steps.add(&cost.steps);
                sols = sols.add(&cost.sols);
            }
            Some((steps, sols))
        })();
        *self.preds.get_mut(i)? = Mark::Done(result.clone());
        result
    }

    fn cond(&mut self, c: &Cond) -> Option<Poly> {
        Some(self.seq(&c.ops)?.steps)
    }

    /// A sequence per arrival: each op one step, then the rest once per solution so far.
    fn seq(&mut self, ops: &[Op]) -> Option<SeqCost> {
        let Some((op, rest)) = ops.split_first() else {
            return Some(SeqCost {
                steps: Poly::default(),
                sols: Poly::constant(1),
            });
        };
        let rest = self.seq(rest)?;
        let one = Poly::constant(1);
        let (own, times) = match op {
            Op::ForEachLandmark { .. } => (Poly::default(), Poly::n()),
            Op::CallPred { pred, .. } => self.pred(pred.0 as usize)?,
            Op::Not(inner) => (self.cond(inner)?, one),
            Op::EvalConcept { concept, .. } => (self.concept(concept.0 as usize)?, one),
            Op::EvalTrp { trp, .. } => (self.trp(trp.0 as usize)?, one),
            // A shared subterm's computation is added once per tick by `tick_bound`.
            Op::Memo { .. } | Op::CallBuiltin { .. } | Op::Compare { .. } | Op::Move { .. } => {
                (Poly::default(), one)
            }
        };
        Some(SeqCost {
            steps: Poly::constant(1).add(&own).add(&times.mul(&rest.steps)?),
            sols: times.mul(&rest.sols)?,
        })
    }

    fn memo(&mut self, call: &MemoCall) -> Option<Poly> {
        match call {
            MemoCall::Builtin { .. } => Some(Poly::default()),
            MemoCall::Concept { concept, .. } => self.concept(concept.0 as usize),
            MemoCall::Trp { trp, .. } => self.trp(trp.0 as usize),
        }
    }
}

/// The most steps one tick of TRP `top` takes on a state of `n` landmarks, for every `n`; `None`
/// when no polynomial of degree [`MAX_DEGREE`] or less is found.
pub fn tick_bound(p: &Program, top: TrpId) -> Option<Poly> {
    let mut b = Bounds::new(p);
    let mut total = b.trp(top.0 as usize)?;
    for slot in &p.memo_slots {
        total = total.add(&b.memo(&slot.call)?);
    }
    // Trailing zero coefficients say nothing.
    while total.0.last() == Some(&0) {
        total.0.pop();
    }
    Some(total)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polynomials_add_multiply_and_saturate() {
        let a = Poly(vec![3, 2]);
        let b = Poly(vec![1, 0, 4]);
        assert_eq!(a.add(&b), Poly(vec![4, 2, 4]));
        assert_eq!(a.mul(&b), Some(Poly(vec![3, 2, 12, 8])));
        assert_eq!(a.max(&b), Poly(vec![3, 2, 4]));
        assert_eq!(b.eval(10), 401);
        assert_eq!(Poly(vec![1, u64::MAX]).eval(2), u64::MAX);
        let high = Poly(vec![0, 0, 0, 0, 1]);
        assert_eq!(high.mul(&high), None);
    }
}
