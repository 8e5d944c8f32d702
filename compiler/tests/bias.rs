//! A checked `learn` block is handed over as data: the `Bias` of examples/nav/wander.trp.

use std::path::PathBuf;
use trp_compiler::bias::{ArgMode, EvalFn, Noise, Recall, Settings};
use trp_compiler::symbols::CheckedType;

#[test]
fn wander_has_its_bias_as_data() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../examples/nav/wander.trp");
    let c = trp_compiler::compile_files(&[path]);
    assert!(!c.has_errors());
    let [bias] = c.semantics.biases.as_slice() else {
        panic!("one learn block, got {:?}", c.semantics.biases);
    };
    assert_eq!(bias.target_name, "wander");
    let head = bias.head.as_ref().expect("a head");
    assert_eq!(head.name, "wander");
    assert_eq!(head.args.len(), 1);
    assert_eq!(head.args[0].mode, ArgMode::Input);
    assert_eq!(head.args[0].ty, CheckedType::State);
    let result = head.result.expect("-> #Action");
    assert_eq!(
        (result.mode, result.ty),
        (ArgMode::Constant, CheckedType::Action)
    );
    assert!(!bias.body.is_empty());
    let closest = bias
        .body
        .iter()
        .find(|m| m.name == "closest_obst")
        .expect("closest_obst in the body");
    let modes: Vec<char> = closest.args.iter().map(|a| a.mode.symbol()).collect();
    assert_eq!(modes, ['+', '-', '-', '-']);
    assert_eq!(closest.recall, Recall::All);
    assert_eq!(bias.compare, [CheckedType::Radians]);
    let s = bias.settings;
    assert_eq!(
        (s.noise, s.minpos, s.clauselength),
        (Noise::Fraction(0.05), 5, 4)
    );
    // The rest are Aleph's defaults.
    let d = Settings::default();
    assert_eq!(
        (s.minacc, s.evalfn, s.nodes, s.i),
        (d.minacc, EvalFn::Coverage, 5000, 2)
    );
    assert_eq!(bias.explicit, ["noise", "minpos", "clauselength"]);
}

#[test]
fn recall_and_evalfn_settings_reach_the_bias() {
    let c = trp_compiler::compile_source(
        "b.trp",
        "use nav::{State, Meters, closest_obst};\n\
         trp w(S: State) -> Action { go_fwd. }\n\
         learn w {\n\
             head w(+State) -> #Action;\n\
             body closest_obst(+State, -Landmark, -Meters, -Radians);\n\
             set recall = 2, evalfn = laplace, nosie = 1;\n\
         }\n",
    );
    // The misspelt setting is an error, but the block's other settings are still read.
    assert_eq!(
        c.error_count(),
        1,
        "{}",
        c.render(false, Default::default())
    );
    assert_eq!(c.diagnostics[0].code, trp_compiler::codes::UNKNOWN_SETTING);
    let bias = &c.semantics.biases[0];
    assert_eq!(bias.settings.evalfn, EvalFn::Laplace);
    assert_eq!(bias.body[0].recall, Recall::AtMost(2));
}

/// `noise` below 1 is a fraction, a whole number Aleph's count; anything else is E0135.
#[test]
fn noise_is_a_fraction_or_a_count() {
    let noise = |value: &str| {
        let c = trp_compiler::compile_source(
            "n.trp",
            &format!(
                "use nav::{{State}};\n\
                 trp w(S: State) -> Action {{ go_fwd. }}\n\
                 learn w {{\n\
                     head w(+State) -> #Action;\n\
                     set noise = {value};\n\
                 }}\n"
            ),
        );
        let codes: Vec<_> = c.diagnostics.iter().map(|d| d.code).collect();
        (c.semantics.biases[0].settings.noise, codes)
    };
    assert_eq!(noise("0.05"), (Noise::Fraction(0.05), vec![]));
    assert_eq!(noise("3"), (Noise::Count(3), vec![]));
    assert_eq!(noise("0"), (Noise::Count(0), vec![]));
    for bad in ["-1", "-0.05", "2.5", "3 m", "lots"] {
        let (kept, codes) = noise(bad);
        assert_eq!(kept, Settings::default().noise, "{bad}");
        assert_eq!(codes, [trp_compiler::codes::BAD_SETTING], "{bad}");
    }
}

/// The book's table of settings is generated from `trp_compiler::bias::SETTINGS`; this fails
/// when it is stale. Regenerate with `UPDATE_SETTINGS=1 cargo test -p trp-compiler --test bias`.
#[test]
fn the_book_lists_every_setting_as_the_checker_knows_it() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../book/src/reference/language.md");
    let page = std::fs::read_to_string(&path).expect("the language reference");
    let begin = "<!-- settings: generated from compiler/src/bias.rs -->\n";
    let end = "<!-- end of settings -->";
    let (Some(a), Some(b)) = (page.find(begin), page.find(end)) else {
        panic!("{} has no generated settings table", path.display());
    };
    let table = trp_compiler::bias::settings_table();
    let current = &page[a + begin.len()..b];
    if std::env::var_os("UPDATE_SETTINGS").is_some() {
        let updated = format!("{}{table}{}", &page[..a + begin.len()], &page[b..]);
        std::fs::write(&path, updated).expect("write the language reference");
        return;
    }
    assert!(
        current == table,
        "the settings table in {} is stale; run `UPDATE_SETTINGS=1 cargo test -p trp-compiler --test bias`",
        path.display()
    );
}
