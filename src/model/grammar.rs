//! Labels read by their parts, for the spellings no list names (`assets/landmarks.json`,
//! section `grammar`).
//!
//! Grammar of a label (after [`crate::model::landmarks`] has found no spelling of its table):
//!
//! ```text
//! label    := [subject ':'] side? body side?      (one side, first or last)
//! side     := 'r' | 'right' | 'l' | 'left'        (last only after a separator or as a word)
//! body     := part+                                (separators ' ' '.' '_' '-' dropped, case free)
//! part     := word | abbreviation | letter
//! abbreviation := the first two letters or more of a word of the vocabulary
//! letter   := 'l' (lateral) | 'm' (medial)
//! ```
//!
//! A body may read in several ways (`knl`: `kn` + `l`; `kneel`: `knee` + `l` or `kne` + `el`):
//! every reading is tried. A reading names a set of concepts (`{knee, lateral}`); a role is
//! played when that set is one of the role's `parts` (order free: `LatKnee` and `KneeLat` are
//! the same). The readings that name a role must all name the same one, or the label is
//! ambiguous and plays none; among them the one with the fewest parts is the label's "how".
//! Digits are never read: a numbered label is a cluster marker (`RTH1`), and the table names the
//! numbered landmarks it knows (`RKNE1`).
//!
//! Examples: `R.TO` → right, `to` (toe) → toe; `LLEPI` → left, `l` (lateral) + `epi`
//! (epicondyle) → knee_lat; `LKNL`/`LKNM` (Vicon's cluster-calibration knee markers) → left,
//! `kn` (knee) + `l`/`m` → knee_lat/knee_med; `Sub01:R_Ank_Med` → right, `ank` + `med` →
//! ankle_med. An epicondyle without a segment word is the femur's: lower-limb sets name the
//! knee's so, and the elbow's spellings (`LEP`, `HLE`) are in the table, read first.

use std::collections::{BTreeMap, BTreeSet};
use std::sync::OnceLock;

use serde::Deserialize;

const TABLE_JSON: &str = include_str!("../../assets/landmarks.json");

/// Shortest abbreviation of a word.
pub const MIN_ABBREVIATION: usize = 2;
/// Readings kept per label (a label of a few parts has a handful).
const MAX_READINGS: usize = 64;
/// Partial readings tried per label at most (a hostile label cannot make the search long).
const MAX_STEPS: usize = 4096;
/// Longest body read (letters); a longer label is no landmark's.
pub const MAX_BODY: usize = 40;

#[derive(Clone, Debug, Deserialize)]
struct WordJson {
    concept: String,
    words: Vec<String>,
}

#[derive(Clone, Debug, Deserialize)]
struct RoleJson {
    role: String,
    parts: Vec<Vec<String>>,
}

#[derive(Clone, Debug, Deserialize)]
struct GrammarJson {
    letters: BTreeMap<String, String>,
    words: Vec<WordJson>,
    roles: Vec<RoleJson>,
}

#[derive(Clone, Debug, Deserialize)]
struct FileJson {
    grammar: GrammarJson,
}

/// The vocabulary and the roles' parts.
#[derive(Clone, Debug)]
pub struct Grammar {
    /// (word, concept), whole words.
    words: Vec<(String, String)>,
    /// Single letters and their concept.
    letters: BTreeMap<char, String>,
    /// Role → sets of concepts that name it.
    roles: Vec<(String, Vec<BTreeSet<String>>)>,
}

/// One part of a reading: the text of the label and the concept it names.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Part {
    pub text: String,
    pub concept: String,
}

/// What the grammar makes of a label's body (side removed).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Reading {
    /// The body names `role`, read as `parts`.
    Role { role: String, parts: Vec<Part> },
    /// The body reads as these parts, whose concepts name no role.
    NoRole { parts: Vec<Part> },
    /// Readings of the body name different roles.
    Ambiguous { roles: Vec<String> },
    /// No reading covers the body: `rest` is where the vocabulary stops (after `read`).
    Unread { read: String, rest: String },
}

impl Grammar {
    /// Parses the `grammar` section of a landmark table's JSON.
    pub fn parse(json: &str) -> Result<Grammar, String> {
        let f: FileJson = serde_json::from_str(json).map_err(|e| e.to_string())?;
        let g = f.grammar;
        let concepts: BTreeSet<String> = g
            .words
            .iter()
            .map(|w| w.concept.clone())
            .chain(g.letters.values().cloned())
            .collect();
        let mut words = Vec::new();
        for w in &g.words {
            for word in &w.words {
                let word = word.to_lowercase();
                if word.len() < MIN_ABBREVIATION || !word.chars().all(|c| c.is_ascii_lowercase()) {
                    return Err(format!(
                        "grammar word '{word}': two letters or more, a–z only"
                    ));
                }
                words.push((word, w.concept.clone()));
            }
        }
        let mut letters = BTreeMap::new();
        for (l, c) in &g.letters {
            let mut chars = l.chars();
            match (chars.next(), chars.next()) {
                (Some(ch), None) if ch.is_ascii_lowercase() => {
                    letters.insert(ch, c.clone());
                }
                _ => return Err(format!("grammar letter '{l}': one letter a–z")),
            }
        }
        let mut roles = Vec::new();
        for r in g.roles {
            let mut sets = Vec::new();
            for p in r.parts {
                if let Some(bad) = p.iter().find(|c| !concepts.contains(*c)) {
                    return Err(format!(
                        "grammar role {}: concept '{bad}' is no word's",
                        r.role
                    ));
                }
                sets.push(p.into_iter().collect::<BTreeSet<_>>());
            }
            roles.push((r.role, sets));
        }
        Ok(Grammar {
            words,
            letters,
            roles,
        })
    }

    /// The roles the grammar can name.
    pub fn roles(&self) -> impl Iterator<Item = &str> {
        self.roles.iter().map(|(r, _)| r.as_str())
    }

    /// The concepts of the parts that can start at `at` (with their length).
    fn parts_at(&self, body: &str, at: usize) -> Vec<(usize, String)> {
        let rest = &body[at..];
        let mut out: Vec<(usize, String)> = Vec::new();
        for (word, concept) in &self.words {
            // Every abbreviation of the word that the body holds here.
            let common = word
                .bytes()
                .zip(rest.bytes())
                .take_while(|(a, b)| a == b)
                .count();
            for len in MIN_ABBREVIATION..=common {
                if !out.iter().any(|(l, c)| *l == len && c == concept) {
                    out.push((len, concept.clone()));
                }
            }
        }
        if let Some(c) = rest.chars().next().and_then(|ch| self.letters.get(&ch)) {
            out.push((1, c.clone()));
        }
        out
    }

    /// Every reading of a body (lower case, no separators), up to [`MAX_READINGS`].
    fn readings(&self, body: &str) -> (Vec<Vec<Part>>, usize) {
        let mut done = Vec::new();
        let mut furthest = 0;
        let mut stack: Vec<(usize, Vec<Part>)> = vec![(0, Vec::new())];
        let mut steps = 0;
        while let Some((at, parts)) = stack.pop() {
            steps += 1;
            if steps > MAX_STEPS {
                break;
            }
            furthest = furthest.max(at);
            if at == body.len() {
                done.push(parts);
                if done.len() >= MAX_READINGS {
                    break;
                }
                continue;
            }
            for (len, concept) in self.parts_at(body, at) {
                let mut p = parts.clone();
                p.push(Part {
                    text: body[at..at + len].to_string(),
                    concept,
                });
                stack.push((at + len, p));
            }
        }
        (done, furthest)
    }

    /// Reads a label's body (side and subject removed, lower case, no separators).
    pub fn read(&self, body: &str) -> Reading {
        if body.is_empty() || body.len() > MAX_BODY || !body.chars().all(|c| c.is_ascii_lowercase())
        {
            return Reading::Unread {
                read: String::new(),
                rest: body.to_string(),
            };
        }
        let (readings, furthest) = self.readings(body);
        if readings.is_empty() {
            return Reading::Unread {
                read: body[..furthest].to_string(),
                rest: body[furthest..].to_string(),
            };
        }
        let mut named: Vec<(String, Vec<Part>)> = Vec::new();
        for parts in &readings {
            let set: BTreeSet<String> = parts.iter().map(|p| p.concept.clone()).collect();
            if let Some((role, _)) = self.roles.iter().find(|(_, sets)| sets.contains(&set)) {
                named.push((role.clone(), parts.clone()));
            }
        }
        let roles: BTreeSet<&String> = named.iter().map(|(r, _)| r).collect();
        match roles.len() {
            0 => {
                let mut r = readings;
                r.sort_by_key(Vec::len);
                Reading::NoRole {
                    parts: r.swap_remove(0),
                }
            }
            1 => {
                named.sort_by_key(|(_, p)| p.len());
                let (role, parts) = named.swap_remove(0);
                Reading::Role { role, parts }
            }
            _ => Reading::Ambiguous {
                roles: roles.into_iter().cloned().collect(),
            },
        }
    }
}

/// The embedded grammar.
pub fn grammar() -> &'static Grammar {
    static G: OnceLock<Grammar> = OnceLock::new();
    // Checked by a test (`the_grammar_parses`): a broken embedded table is a programming error.
    G.get_or_init(|| Grammar::parse(TABLE_JSON).expect("assets/landmarks.json grammar is valid"))
}

/// The parts of a reading in words: `'kn' knee + 'l' lateral`.
pub fn describe(parts: &[Part]) -> String {
    parts
        .iter()
        .map(|p| format!("'{}' {}", p.text, p.concept))
        .collect::<Vec<_>>()
        .join(" + ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_grammar_parses() {
        let g = Grammar::parse(TABLE_JSON).unwrap();
        assert!(g.roles().any(|r| r == "knee_lat"));
    }

    fn role(body: &str) -> Option<String> {
        match grammar().read(body) {
            Reading::Role { role, .. } => Some(role),
            _ => None,
        }
    }

    /// The labels of issue 25 read by their parts.
    #[test]
    fn parts_name_roles() {
        assert_eq!(role("to").as_deref(), Some("toe"));
        assert_eq!(role("lepi").as_deref(), Some("knee_lat"));
        assert_eq!(role("mepi").as_deref(), Some("knee_med"));
        assert_eq!(role("knl").as_deref(), Some("knee_lat"));
        assert_eq!(role("knm").as_deref(), Some("knee_med"));
        assert_eq!(role("ankmed").as_deref(), Some("ankle_med"));
        assert_eq!(role("latmalleolus").as_deref(), Some("ankle_lat"));
        assert_eq!(role("medepicondylehumerus").as_deref(), Some("elbow_med"));
        match grammar().read("knl") {
            Reading::Role { parts, .. } => assert_eq!(describe(&parts), "'kn' knee + 'l' lateral"),
            r => panic!("{r:?}"),
        }
    }

    /// Cluster markers, numbered labels and words outside the vocabulary name nothing.
    #[test]
    fn what_is_not_a_landmark() {
        for body in [
            "th1",
            "kax",
            "lat",
            "med",
            "bicep",
            "kd1",
            "tip",
            "fasuperior",
        ] {
            assert_eq!(role(body), None, "{body}");
        }
        assert!(matches!(grammar().read("lat"), Reading::NoRole { .. }));
        assert!(matches!(
            grammar().read("kax"),
            Reading::Unread { ref rest, .. } if rest == "kax"
        ));
    }
}
