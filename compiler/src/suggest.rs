//! "Did you mean" suggestions by edit distance, and the article before a kind of definition.

/// `word` with its indefinite article: "an enum", "a predicate", "a TRP".
pub fn with_article(word: &str) -> String {
    let vowel = word
        .chars()
        .next()
        .is_some_and(|c| matches!(c, 'a' | 'e' | 'i' | 'o' | 'u'));
    format!("{} {word}", if vowel { "an" } else { "a" })
}

/// The candidate closest to `name` by Damerau-Levenshtein distance, if it is close enough to be
/// a likely typo: at most a third of the name's length (at least one edit for names of three
/// characters or more; names as short as `S` or `L` get no suggestion, since every other short
/// name is one edit away), and not `name` itself. Ties go to the first candidate in sorted
/// order, so suggestions are stable.
pub fn closest<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let len = name.chars().count();
    if len < 3 {
        return None;
    }
    let limit = (len / 3).max(1);
    let mut best: Option<(usize, &'a str)> = None;
    for c in candidates {
        if c == name {
            continue;
        }
        let d = strsim::damerau_levenshtein(name, c);
        let better = match best {
            None => true,
            Some((bd, bc)) => d < bd || (d == bd && c < bc),
        };
        if d <= limit && better {
            best = Some((d, c));
        }
    }
    best.map(|(_, c)| c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn suggests_typos_but_not_unrelated_names() {
        let names = ["closest_obst", "landmark", "dist"];
        assert_eq!(closest("clsest_obst", names), Some("closest_obst"));
        assert_eq!(closest("landmrak", names), Some("landmark"));
        assert_eq!(closest("wander", names), None);
        assert_eq!(closest("dist", names), None);
        assert_eq!(closest("L", ["S", "D"]), None);
        assert_eq!(closest("Stat", ["Action", "State"]), Some("State"));
    }

    #[test]
    fn articles() {
        assert_eq!(with_article("enum"), "an enum");
        assert_eq!(with_article("predicate"), "a predicate");
        assert_eq!(with_article("concept"), "a concept");
        assert_eq!(with_article("TRP"), "a TRP");
    }
}
