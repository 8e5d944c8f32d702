//! Type and unit mismatches, with the literal to write instead (printed by the one printer).

use super::*;

impl<'a> Cx<'a, '_> {
    pub(super) fn mismatch(&mut self, span: Span, found: CheckedType, expected: CheckedType) {
        self.diags.push(
            Diagnostic::error(
                codes::TYPE_MISMATCH,
                format!(
                    "expected `{}`, found `{}`",
                    expected.display(self.symbols),
                    found.display(self.symbols)
                ),
            )
            .at(
                self.file,
                span,
                format!("this is `{}`", found.display(self.symbols)),
            ),
        );
    }

    /// A number literal whose unit does not fit, with the literal to write instead.
    pub(super) fn unit_error(
        &self,
        value: f64,
        unit: Option<Unit>,
        span: Span,
        expected: CheckedType,
        other_side: Option<(Span, String)>,
    ) -> Diagnostic {
        // Literals in messages and fixes are written by the one printer.
        use trp_grammar::printer::print_quantity as quantity;
        let written = quantity(value, unit);
        let found = literal_type(unit);
        let v = quantity(value, None);
        // A magnitude beyond a full turn was surely meant in degrees.
        let (fix, replacement) = match expected {
            CheckedType::Radians if value.abs() > std::f64::consts::TAU => {
                let deg = quantity(value, Some(Unit::Deg));
                (format!("write `{deg}` (or convert it to radians)"), deg)
            }
            CheckedType::Radians => {
                let rad = quantity(value, Some(Unit::Rad));
                let deg = quantity((value.to_degrees() * 10.0).round() / 10.0, Some(Unit::Deg));
                (format!("write `{rad}` or `{deg}`"), rad)
            }
            CheckedType::Meters => {
                let m = quantity(value, Some(Unit::M));
                (format!("write `{m}`"), m)
            }
            _ => (format!("write `{v}` without a unit"), v.clone()),
        };
        let mut d = Diagnostic::error(
            codes::UNIT_MISMATCH,
            format!(
                "`{written}` is `{}` but `{}` is expected here",
                found.display(self.symbols),
                expected.display(self.symbols)
            ),
        )
        .at(
            self.file,
            span,
            match unit {
                None => "a number without a unit".to_string(),
                Some(_) => format!("this is `{}`", found.display(self.symbols)),
            },
        );
        if let Some((s, what)) = other_side {
            d = d.label(self.file, s, what);
        }
        d.help(fix).fix(self.file, span, replacement)
    }
}
