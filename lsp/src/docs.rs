//! Documentation shown by hover and completion for what has no doc comment in a source file:
//! the primitive actions, the built-in types and the units. The `nav` predicates' own
//! documentation is their doc comments in `nav.trp`, read from the compilation.

use trp_runtime::Action;

/// What a primitive action does.
pub fn action_doc(a: Action) -> &'static str {
    match a {
        Action::GoFwd => "Drive forward at the cruise speed.",
        Action::GoBackward => "Drive backward (reversing away from something close in front).",
        Action::TurnLeft => "Turn on the spot to the left (counter-clockwise).",
        Action::TurnRight => "Turn on the spot to the right (clockwise).",
        Action::Stop => "Stand still.",
        Action::Nil => {
            "What a TRP answers when its goal holds (`goal` rule): nothing to do; the caller's \
             next rule applies."
        }
    }
}

/// The built-in types, always in scope.
pub const TYPE_DOCS: [(&str, &str); 9] = [
    (
        "State",
        "The robot's perception at one tick: landmarks, goal, scan.",
    ),
    (
        "Landmark",
        "A natural landmark seen in the scan (see `nav::LandmarkKind`).",
    ),
    ("Pose", "A position and heading."),
    ("Point", "A position."),
    (
        "Meters",
        "A distance; numbers of this type are written with `m`.",
    ),
    (
        "Radians",
        "An angle; numbers of this type are written with `rad` or `deg`.",
    ),
    ("Real", "A number without a unit."),
    ("Bool", "`true` or `false`."),
    ("Action", "A primitive action or a TRP: what a TRP answers."),
];

/// The units a number can carry.
pub const UNITS: [(&str, &str); 3] = [
    ("m", "metres (`Meters`)"),
    ("rad", "radians (`Radians`)"),
    ("deg", "degrees (`Radians`, converted by the compiler)"),
];

/// The unit of a numeric type's values, as written after a number.
pub fn unit_of(type_name: &str) -> Option<&'static str> {
    match type_name {
        "Meters" => Some("`m` (metres)"),
        "Radians" => Some("`rad` (radians) or `deg` (degrees)"),
        "Real" => Some("none (a plain number)"),
        _ => None,
    }
}
