//! The glossary section: the report's own terms, each defined once, and the first use of
//! each on the page linked to its definition. Linking runs on the rendered page, so a
//! sentence computed by a node (a verdict, a reading) links like the template's text.
//! Only text between tags is read; `<svg>`, `<style>`, `<code>`, `<pre>`, links, headings
//! and the contents bar are left as they are. A term the page never uses is not listed.

use crate::html::escape;

pub struct Term {
    /// The anchor: `term-<id>`.
    pub id: &'static str,
    pub term: &'static str,
    /// The spellings that count as a use, matched as whole words (case as written).
    pub spellings: &'static [&'static str],
    pub definition: &'static str,
}

/// In the order the glossary lists them.
pub const TERMS: &[Term] = &[
    Term {
        id: "held-out",
        term: "held out",
        spellings: &["held-out", "held out", "Held-out", "Held out"],
        definition: "A variant scored where it did not train: at the sites outside its training set, and at each of its training sites by \
                     its leave-one-site-out refit (see refit), where the method can refit.",
    },
    Term {
        id: "like-for-like",
        term: "like for like",
        spellings: &["like for like", "like-for-like", "Like for like", "Like-for-like"],
        definition: "Two variants compared only at the sites where both have a score, paired by site, so that neither is scored at sites the \
                     other never saw. Comparing one variant's held-out sites with another's would compare different sites.",
    },
    Term {
        id: "refit",
        term: "refit",
        spellings: &["refits", "refitted", "refit"],
        definition: "The variant fitted again without one of its training sites (same method, options and random stream; an annealing \
                     variant's base is refitted too), then scored at the left-out site. Three-point fits and clusterings whose clusters \
                     would empty cannot be refitted.",
    },
    Term {
        id: "site-bootstrap",
        term: "site bootstrap",
        spellings: &["site-bootstrap", "site bootstrap", "Site-bootstrap", "Site bootstrap"],
        definition: "An interval from resampling the sites with replacement, a site's seatings moving together, because most of the \
                     variance of the errors is between sites: the site is the unit, not the seating.",
    },
    Term {
        id: "holm",
        term: "Holm",
        spellings: &["Holm"],
        definition: "Holm's step-down adjustment of the p values of one named family of tests (a conclusion's contrasts, Table II's adjacent \
                     rows), so that the chance of any false finding in the family stays at most α.",
    },
    Term {
        id: "wilcoxon",
        term: "Wilcoxon signed-rank test",
        spellings: &["Wilcoxon"],
        definition: "The distribution-free paired test on per-site differences (scipy.stats.wilcoxon). With n sites its exact form cannot give \
                     a p below 2 / 2ⁿ (0.0625 at 5 sites, two-sided).",
    },
    Term {
        id: "equivalence",
        term: "equivalence p",
        spellings: &["equivalence p", "Equivalence p", "equivalence"],
        definition: "The p of two one-sided paired t-tests (TOST) against a difference beyond ±[statistics] min_effect_mm, the smallest \
                     difference that matters: below α, the two are shown to differ by less than that.",
    },
    Term {
        id: "prediction-interval",
        term: "prediction interval",
        spellings: &["prediction interval"],
        definition: "Where the mean error at one new site is expected to fall (Student's t over the per-site held-out means): wider than the \
                     interval of the mean over the sites, which is where the average over many sites falls.",
    },
    Term {
        id: "fle",
        term: "FLE",
        spellings: &["FLE"],
        definition: "Fiducial localisation error: the spread of repeated touches of one site about their own mean, pooled over every \
                     seating of the dataset, the touches' own repeatability.",
    },
    Term {
        id: "fle-eff",
        term: "FLE_eff",
        spellings: &["FLE_eff"],
        definition: "FLE / sqrt(reps): the localisation error of a training site's mean over its reps, the noise a fit to the means sees.",
    },
    Term {
        id: "tre",
        term: "TRE",
        spellings: &["TRE"],
        definition: "Target registration error predicted from FLE_eff and the training sites' layout by Fitzpatrick, West & Maurer's formula \
                     (1998, their eq. 46): what measurement noise alone would give.",
    },
    Term {
        id: "ps",
        term: "PS",
        spellings: &["PS"],
        definition: "The paper's probability of success, eq. (18): the one-sided lower Clopper-Pearson bound of the peg-in-hole success \
                     fraction at the run's confidence level.",
    },
    Term {
        id: "typicality",
        term: "typicality",
        spellings: &["joint typicality", "typicality", "typical"],
        definition: "How central the paper's number is among the testbeds of an ensemble: min(1, 2 min(F, G)), F and G the shares of \
                     testbeds at or below and at or above it; below 0.05 is outside the central 95 %. Joint typicality does the same for \
                     the seven Table II means at once (docs/methods.md).",
    },
    Term {
        id: "knee",
        term: "knee",
        spellings: &["knee"],
        definition: "In a sweep, the smallest training-set size whose median held-out error is within 5 % of the largest size's.",
    },
    Term {
        id: "leaving-it-out",
        term: "Leaving it out",
        spellings: &["Leaving it out"],
        definition: "In the rigid-body check, the mean error at the training site with the largest residual, fitted with it and refitted \
                     without it: how much that one site bends the map.",
    },
];

/// Links the first use of every term in `page` before the `<footer>` and inserts the
/// glossary of the terms used there. A page without a footer comes back as it was.
pub fn link_and_append(page: &str) -> String {
    let Some(end) = page.find("<footer>") else {
        return page.to_string();
    };
    let (linked, used) = link_first_uses(&page[..end]);
    if used.is_empty() {
        return page.to_string();
    }
    let mut out = linked;
    out.push_str("<section id=\"glossary\">\n<h2>Terms</h2>\n<dl class=\"glossary\">\n");
    for t in TERMS.iter().filter(|t| used.contains(&t.id)) {
        out.push_str(&format!("<dt id=\"term-{}\">{}</dt><dd>{}</dd>\n", t.id, escape(t.term), escape(t.definition)));
    }
    out.push_str("</dl>\n</section>\n\n");
    out.push_str(&page[end..]);
    out
}

/// Elements whose text is not linked: links cannot nest, code is literal, headings and the
/// contents bar are navigation, and SVG, style and the head are not prose.
const SKIPPED: &[&str] = &["svg", "style", "head", "code", "pre", "a", "h1", "h2", "h3", "h4", "nav", "title", "script", "dt"];

fn link_first_uses(html: &str) -> (String, Vec<&'static str>) {
    let mut out = String::with_capacity(html.len() + 4096);
    let mut used: Vec<&'static str> = Vec::new();
    let mut skip: Vec<&str> = Vec::new();
    let mut rest = html;
    while !rest.is_empty() {
        if let Some(tag_end) = rest.starts_with('<').then(|| rest.find('>')).flatten() {
            let tag = &rest[..=tag_end];
            track(tag, &mut skip);
            out.push_str(tag);
            rest = &rest[tag_end + 1..];
            continue;
        }
        let text_end = rest.find('<').unwrap_or(rest.len());
        let text = &rest[..text_end];
        if skip.is_empty() {
            out.push_str(&link_text(text, &mut used));
        } else {
            out.push_str(text);
        }
        rest = &rest[text_end..];
    }
    (out, used)
}

/// Keeps the stack of open skipped elements; void and self-closing tags change nothing.
fn track<'a>(tag: &'a str, skip: &mut Vec<&'a str>) {
    let inner = tag.trim_start_matches('<').trim_end_matches('>');
    if inner.starts_with('!') || inner.starts_with('?') || inner.ends_with('/') {
        return;
    }
    let (closing, body) = match inner.strip_prefix('/') {
        Some(b) => (true, b),
        None => (false, inner),
    };
    let name = body.split(|c: char| c.is_whitespace()).next().unwrap_or("");
    if !SKIPPED.iter().any(|s| s.eq_ignore_ascii_case(name)) {
        return;
    }
    if closing {
        if let Some(at) = skip.iter().rposition(|s| s.eq_ignore_ascii_case(name)) {
            skip.truncate(at);
        }
    } else {
        skip.push(name);
    }
}

/// Links, in one text run, the first use of each term not used before on the page.
fn link_text(text: &str, used: &mut Vec<&'static str>) -> String {
    let mut out = String::with_capacity(text.len());
    let mut at = 0;
    while at < text.len() {
        let found = TERMS
            .iter()
            .filter(|t| !used.contains(&t.id))
            .flat_map(|t| t.spellings.iter().filter_map(move |s| find_word(&text[at..], s).map(|i| (at + i, s.len(), t))))
            // The earliest use; at one place the longest spelling ("joint typicality" over "typical").
            .min_by_key(|&(i, len, _)| (i, usize::MAX - len));
        let Some((i, len, term)) = found else {
            break;
        };
        out.push_str(&text[at..i]);
        out.push_str(&format!("<a class=\"term\" href=\"#term-{}\">{}</a>", term.id, &text[i..i + len]));
        used.push(term.id);
        at = i + len;
    }
    out.push_str(&text[at..]);
    out
}

/// The first place `word` occurs in `text` with no letter, digit or `_` on either side.
fn find_word(text: &str, word: &str) -> Option<usize> {
    let is_word = |c: char| c.is_alphanumeric() || c == '_';
    let mut from = 0;
    while let Some(i) = text[from..].find(word).map(|i| from + i) {
        let before = text[..i].chars().next_back();
        let after = text[i + word.len()..].chars().next();
        if !before.is_some_and(is_word) && !after.is_some_and(is_word) {
            return Some(i);
        }
        from = i + word.len();
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_use_is_linked_and_only_it() {
        let page = "<p>Holm here and Holm again.</p>\n<footer>f</footer>";
        let out = link_and_append(page);
        assert!(out.contains("<p><a class=\"term\" href=\"#term-holm\">Holm</a> here and Holm again.</p>"), "{out}");
        assert!(out.contains("<dt id=\"term-holm\">Holm</dt>"));
        assert!(out.find("id=\"glossary\"").unwrap() < out.find("<footer>").unwrap());
    }

    #[test]
    fn skipped_elements_and_attributes_are_not_linked() {
        let page = "<h2>Holm</h2><span title=\"Holm\"><code>Holm</code></span><svg><text>TRE</text></svg><p>TRE and FLE_eff</p><footer></footer>";
        let out = link_and_append(page);
        assert!(
            out.starts_with(
                "<h2>Holm</h2><span title=\"Holm\"><code>Holm</code></span><svg><text>TRE</text></svg><p><a class=\"term\" href=\"#term-tre\">TRE</a>"
            ),
            "{out}"
        );
        // FLE_eff is its own term; FLE inside it is no use of FLE.
        assert!(out.contains("href=\"#term-fle-eff\">FLE_eff</a>"));
        assert!(!out.contains("id=\"term-fle\""));
        assert!(!out.contains("id=\"term-holm\""));
    }

    #[test]
    fn whole_words_only_and_the_longest_spelling_at_a_place() {
        assert_eq!(find_word("PSF and PS", "PS"), Some(8));
        let out = link_and_append("<p>joint typicality, then typical</p><footer></footer>");
        assert!(out.contains("<a class=\"term\" href=\"#term-typicality\">joint typicality</a>, then typical"), "{out}");
    }

    #[test]
    fn a_page_without_terms_or_footer_is_unchanged() {
        assert_eq!(link_and_append("<p>nothing</p><footer></footer>"), "<p>nothing</p><footer></footer>");
        assert_eq!(link_and_append("<p>Holm</p>"), "<p>Holm</p>");
    }

    #[test]
    fn every_term_has_an_anchor_of_its_own() {
        for (i, t) in TERMS.iter().enumerate() {
            assert!(TERMS[i + 1..].iter().all(|u| u.id != t.id), "{}", t.id);
            assert!(!t.spellings.is_empty() && !t.definition.is_empty());
        }
    }
}
