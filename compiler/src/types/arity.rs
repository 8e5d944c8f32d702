//! Arity: call arguments against the callee's signature (count, then each argument's type).

use super::*;

impl<'a> Cx<'a, '_> {
    /// Check call arguments against a signature.
    pub(super) fn args(&mut self, name: &Ident, args: &'a [Term], span: Span, sig: &DefSignature) {
        if args.len() != sig.params.len() {
            let expected: Vec<String> = sig
                .params
                .iter()
                .map(|p| format!("{}: {}", p.name, p.ty.display(self.symbols)))
                .collect();
            self.diags.push(
                Diagnostic::error(
                    codes::WRONG_ARITY,
                    format!(
                        "`{}` takes {} argument{} but {} {} given",
                        name.name,
                        sig.params.len(),
                        if sig.params.len() == 1 { "" } else { "s" },
                        args.len(),
                        if args.len() == 1 { "was" } else { "were" }
                    ),
                )
                .at(
                    self.file,
                    span,
                    format!(
                        "{} argument{}",
                        args.len(),
                        if args.len() == 1 { "" } else { "s" }
                    ),
                )
                .note(format!("`{}({})`", name.name, expected.join(", "))),
            );
            for a in args {
                self.synth(a);
            }
            return;
        }
        for (a, p) in args.iter().zip(&sig.params) {
            self.check_term(a, p.ty);
        }
    }
}
