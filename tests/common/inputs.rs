//! The fuzzers' inputs: text near each format (basis specs, CSV and JSON knot files, scene and strand
//! files), clean and hostile, shared by the library's fuzzers and the command line's.
#![allow(dead_code)]

use matspline::spline::spec;
use proptest::prelude::*;

/// Cases per target in `cargo test`.
pub const CASES: u32 = 192;

pub fn config() -> ProptestConfig {
    let cases = std::env::var("MATSPLINE_FUZZ_CASES")
        .ok()
        .and_then(|n| n.parse().ok())
        .unwrap_or(CASES);
    ProptestConfig {
        cases,
        ..ProptestConfig::default()
    }
}

// ---------------------------------------------------------------------------------------------
// Pieces every format is made of.

/// A family's name with some of its own parameters (`docs/conventions.md`), at ordinary values.
pub fn family_spec() -> impl Strategy<Value = String> {
    let families: Vec<(&str, &[&str])> = vec![
        ("bspline", &[]),
        ("beta", &["b1", "b2"]),
        ("beta-gamma", &["g1", "g2"]),
        ("tense-bspline", &["g2"]),
        ("cardinal", &["c"]),
        ("catmull-rom", &[]),
        ("ease", &[]),
        ("skew-left", &[]),
        ("skew-right", &[]),
        ("left", &[]),
        ("right", &[]),
        ("tspline", &["t1", "t2"]),
        ("dspline", &["d1", "d2"]),
        ("mspline", &["i", "s", "g", "t", "d"]),
        ("bezier", &[]),
    ];
    let value = prop_oneof![3 => (-2.0f64..3.0).prop_map(|x| format!("{x}")), 1 => ordinary()];
    (
        prop::sample::select(families),
        prop::collection::vec((any::<bool>(), value), 5),
    )
        .prop_map(|((name, keys), values)| {
            let given: Vec<String> = keys
                .iter()
                .zip(values)
                .filter(|(_, (on, _))| *on)
                .map(|(k, (_, v))| format!("{k}={v}"))
                .collect();
            if given.is_empty() {
                name.to_string()
            } else {
                format!("{name}({})", given.join(", "))
            }
        })
}

/// `bad` in a hostile case, `clean` in a clean one: each fuzzer draws clean files (which should
/// parse and so reach every check downstream) and hostile ones (which mostly should not) alike.
pub fn either<S, T>(h: bool, bad: S, clean: T) -> BoxedStrategy<String>
where
    S: Strategy<Value = String> + 'static,
    T: Strategy<Value = String> + 'static,
{
    if h { bad.boxed() } else { clean.boxed() }
}

pub fn ordinary() -> impl Strategy<Value = String> {
    prop_oneof![
        4 => (-100.0f64..100.0).prop_map(|x| format!("{x}")),
        1 => (-8i64..8).prop_map(|x| x.to_string()),
    ]
}

/// Numbers as a file may spell them: ordinary, and in hostile cases sometimes at the edges of
/// `f32` and `f64`, subnormal, negative zero or beyond `f64` (`1e400`), or words that are not
/// numbers.
pub fn number_text(h: bool) -> impl Strategy<Value = String> {
    let edges = prop::sample::select(vec![
        "0",
        "-0",
        "1",
        "-1",
        "0.5",
        "1e-320",
        "5e-324",
        "1e-40",
        "3.4e38",
        "3.5e38",
        "1e39",
        "-1e39",
        "1e300",
        "1.5e308",
        "-1.5e308",
        "1.7976931348623157e308",
        "1e308",
        "1e400",
        "-1e400",
        "1e17",
        "1e-17",
        "0.1666666666666666",
        "2.0000000000000004",
        "1e30",
    ])
    .prop_map(String::from);
    let words = prop::sample::select(vec![
        "nan", "NaN", "inf", "-inf", "infinity", "0x10", "1_000", "", " ", "+1", "1.", ".5", "1e",
        "--1", "1,5", "true", "null", "\"1\"",
    ])
    .prop_map(String::from);
    prop_oneof![
        12 => ordinary(),
        2 => either(h, edges, ordinary()),
        1 => either(h, any::<f64>().prop_map(|x| format!("{x:e}")), ordinary()),
        1 => either(h, words, ordinary()),
    ]
}

/// A JSON number where one is expected, or (in hostile cases) something else a file puts there.
pub fn json_number(h: bool) -> impl Strategy<Value = String> {
    let other = prop::sample::select(vec![
        "null",
        "true",
        "\"1\"",
        "[]",
        "{}",
        "[1]",
        "1e400",
        "-1e400",
        "NaN",
        "Infinity",
        "18446744073709551615",
        "18446744073709551616",
        "-9223372036854775809",
    ])
    .prop_map(String::from);
    prop_oneof![
        // What JSON cannot spell as a number (`nan`, `+1`, `.5`) becomes a 0: a map, not a filter,
        // so that long runs are not cut short by rejected cases.
        20 => number_text(h).prop_map(|t| {
            let number = serde_json::from_str::<serde_json::Value>(&t).is_ok_and(|v| v.is_number());
            if number { t } else { "0".to_string() }
        }),
        1 => either(h, other, ordinary()),
    ]
}

/// A basis name: the table's, or (hostile) a near miss or the empty name.
pub fn name(h: bool) -> impl Strategy<Value = String> {
    let known = || prop::sample::select(spec::NAMES.to_vec()).prop_map(String::from);
    let miss = prop::sample::select(vec![
        "",
        "BSPLINE",
        "b-spline",
        "nurbs",
        "catmull",
        "beta_gamma",
        "m",
        "matrix2",
        "é",
    ])
    .prop_map(String::from);
    prop_oneof![12 => known(), 1 => either(h, miss, known())]
}

/// A basis specification: a name, perhaps with parameters (named or not, known or not, repeated,
/// with any number), or `matrix(…)` with about 16 entries; hostile ones also have punctuation out
/// of place, or are any text at all.
pub fn spec_text(h: bool) -> impl Strategy<Value = String> {
    let key = prop::sample::select(vec![
        "b1", "b2", "g1", "g2", "c", "t1", "t2", "d1", "d2", "i", "s", "g", "t", "d", "step", "x",
        "",
    ]);
    let param = (key, number_text(h), prop::bool::weighted(0.9)).prop_map(|(k, v, named)| {
        if named && !k.is_empty() {
            format!("{k}={v}")
        } else {
            v
        }
    });
    let tails = if h {
        vec!["", "", "", "", " ", ")", "(", ",", "="]
    } else {
        vec!["", " "]
    };
    let tail = prop::sample::select(tails);
    let hostile = (
        name(h),
        prop::option::of(prop::collection::vec(param, 0..3)),
        tail.clone(),
    )
        .prop_map(|(n, params, tail)| match params {
            None => format!("{n}{tail}"),
            Some(ps) => format!("{n}({}){tail}", ps.join(", ")),
        });
    let structured = either(h, hostile, family_spec());
    let entries = if h { 14..18 } else { 16..17 };
    let matrix = (
        prop::collection::vec(number_text(h), entries),
        prop::option::of(if h { 0u32..6 } else { 1..5 }),
        tail,
    )
        .prop_map(|(xs, step, tail)| match step {
            Some(s) => format!("matrix({}, step={s}){tail}", xs.join(", ")),
            None => format!("matrix({}){tail}", xs.join(", ")),
        });
    let text = prop_oneof!["[a-z0-9=(),. +\\-e_]{0,40}", any::<String>()];
    prop_oneof![
        8 => structured,
        2 => matrix,
        1 => either(h, text, Just("bspline".to_string())),
    ]
}

/// `text` as it is, or (in a third of hostile cases) with a few characters replaced, removed or duplicated, or cut
/// short: what a damaged or hand-edited file looks like (cuts fall on characters, as the parsers
/// take `&str`).
pub fn damaged(text: String, h: bool) -> impl Strategy<Value = String> {
    let n = text.chars().count().max(1);
    maybe(
        if h { 0.3 } else { 0.0 },
        (
            prop::collection::vec((0..n, 0u8..4, any::<char>()), 1..3),
            prop::option::weighted(0.3, 0..n),
        ),
    )
    .prop_map(move |damage| {
        let mut chars: Vec<char> = text.chars().collect();
        let Some((edits, cut)) = damage else {
            return text.clone();
        };
        for (at, how, c) in edits {
            if chars.is_empty() {
                break;
            }
            let at = at.min(chars.len() - 1);
            match how {
                0 => chars[at] = c,
                1 => {
                    chars.remove(at);
                }
                2 => chars.insert(at, chars[at]),
                _ => chars.insert(at, c),
            }
        }
        if let Some(cut) = cut {
            chars.truncate(cut.min(chars.len()));
        }
        chars.into_iter().collect()
    })
}

/// `true` with probability `p`, which may be 0 or 1 (proptest's own weights may not).
pub fn chance(p: f64) -> BoxedStrategy<bool> {
    if p <= 0.0 {
        Just(false).boxed()
    } else if p >= 1.0 {
        Just(true).boxed()
    } else {
        prop::bool::weighted(p).boxed()
    }
}

/// `Some` of `s` with probability `p`, which may be 0 or 1.
pub fn maybe<S: Strategy + 'static>(p: f64, s: S) -> BoxedStrategy<Option<S::Value>>
where
    S::Value: Clone,
{
    if p <= 0.0 {
        Just(None).boxed()
    } else if p >= 1.0 {
        s.prop_map(Some).boxed()
    } else {
        prop::option::weighted(p, s).boxed()
    }
}

/// A JSON string holding `s`.
pub fn quoted(s: &str) -> String {
    serde_json::to_string(s).expect("a string serialises")
}

/// Optional `"key": value` fields joined into an object, with `stray` a key of no format.
pub fn object(fields: Vec<Option<String>>, stray: bool) -> String {
    let mut fs: Vec<String> = fields.into_iter().flatten().collect();
    if stray {
        fs.push("\"mystery\": 1".into());
    }
    format!("{{{}}}", fs.join(", "))
}

// ---------------------------------------------------------------------------------------------
// What every parsed result must be.

/// A parsed basis is finite, has a step in 1..=4, and its matrix written out as a `matrix(…)`
// ---------------------------------------------------------------------------------------------
// Knot files.

pub fn csv_line(h: bool) -> impl Strategy<Value = String> {
    let comma = prop::sample::select(vec![",", ", ", " , "]);
    let odd = (
        prop::collection::vec(number_text(h), 1..7),
        prop::sample::select(vec![";", " ", "\t", ",,"]),
    )
        .prop_map(|(xs, s)| xs.join(s));
    let comments = prop::sample::select(vec![
        "# a comment",
        "1,2 # after",
        "#",
        "x,y",
        "\u{feff}1,2",
    ])
    .prop_map(String::from);
    prop_oneof![
        24 => (prop::collection::vec(number_text(h), 2..5), comma).prop_map(|(xs, s)| xs.join(s)),
        1 => Just(String::new()),
        1 => Just("# a comment".to_string()),
        1 => either(h, odd, Just("0,0".to_string())),
        1 => either(h, comments, Just("1,2 # after".to_string())),
    ]
}

pub fn csv_text_of(h: bool) -> impl Strategy<Value = String> {
    (
        prop::bool::weighted(0.1),
        prop::collection::vec(csv_line(h), 0..40),
        prop::sample::select(vec!["\n", "\n", "\r\n"]),
    )
        .prop_map(|(bom, lines, nl)| {
            let body = lines.join(nl);
            if bom { format!("\u{feff}{body}") } else { body }
        })
        .prop_flat_map(move |t| damaged(t, h))
}

/// A point: 2 to 4 numbers, or (hostile) too few or too many.
pub fn json_point(h: bool) -> impl Strategy<Value = String> {
    // Clean points have 2 or 3 numbers: a width inline and one in `widths` would be given twice.
    let sizes = if h { 0..7 } else { 2..4 };
    prop_oneof![
        12 => prop::collection::vec(json_number(h), if h { 2..5 } else { 2..4 }),
        1 => prop::collection::vec(json_number(h), sizes),
    ]
    .prop_map(|xs| format!("[{}]", xs.join(",")))
}

/// Points, and as many widths (or, hostile, a different number of them, or something that is
/// not a list of points).
pub fn json_points_widths(h: bool) -> impl Strategy<Value = (String, String)> {
    let points = prop::collection::vec(json_point(h), if h { 0..24 } else { 4..24 });
    (points, 0usize..3, json_number(h)).prop_flat_map(move |(ps, extra, w)| {
        let n = ps.len() + if h { extra } else { 0 };
        let list = format!("[{}]", ps.join(","));
        let widths = format!("[{}]", vec![w; n].join(","));
        let odd = prop::sample::select(vec!["null", "{}", "\"k.csv\"", "[[[1,2]]]", "1"])
            .prop_map(String::from);
        let points = prop_oneof![16 => Just(list.clone()), 1 => either(h, odd, Just(list))];
        (points, Just(widths))
    })
}

pub fn json_points(h: bool) -> impl Strategy<Value = String> {
    json_points_widths(h).prop_map(|(p, _)| p)
}

pub fn json_ends(h: bool) -> impl Strategy<Value = String> {
    let known = || prop::sample::select(vec!["open", "pinned", "closed"]);
    let odd = prop::sample::select(vec!["periodic", "", "Open"]);
    prop_oneof![12 => known(), 1 => if h { odd.boxed() } else { known().boxed() }]
        .prop_map(|e| format!("\"ends\": \"{e}\""))
}

/// A knot file's curve: `knots`, and perhaps `widths`, `basis` and `ends`.
pub fn json_curve(h: bool) -> impl Strategy<Value = String> {
    (
        json_points_widths(h),
        prop::bool::weighted(0.2),
        prop::option::weighted(0.5, spec_text(h)),
        prop::option::weighted(0.5, json_ends(h)),
        chance(if h { 0.03 } else { 0.0 }),
    )
        .prop_map(|((knots, widths), with_widths, basis, ends, stray)| {
            object(
                vec![
                    Some(format!("\"knots\": {knots}")),
                    with_widths.then(|| format!("\"widths\": {widths}")),
                    basis.map(|b| format!("\"basis\": {}", quoted(&b))),
                    ends,
                ],
                stray,
            )
        })
}

pub fn json_text_of(h: bool) -> impl Strategy<Value = String> {
    let odd = prop_oneof![
        (1usize..200).prop_map(|depth| "[".repeat(depth) + &"]".repeat(depth)),
        Just("{\"curves\": [], \"curves\": []}".to_string()),
    ];
    let file = prop_oneof![
        6 => json_points(h),
        10 => prop::collection::vec(json_curve(h), 0..6)
            .prop_map(|cs| format!("{{\"curves\": [{}]}}", cs.join(", "))),
        1 => either(h, odd, Just("[[0,0],[1,1],[2,0],[3,1]]".to_string())),
    ];
    file.prop_flat_map(move |t| damaged(t, h))
}

// ---------------------------------------------------------------------------------------------
// Scene files.

pub fn scene_text_of(h: bool) -> impl Strategy<Value = String> {
    let size = || {
        let odd =
            prop::sample::select(vec!["0", "16385", "4294967296", "-1", "1.5", "1e9", "null"])
                .prop_map(String::from);
        let fine = || (16u32..700).prop_map(|x| x.to_string());
        prop_oneof![12 => fine(), 1 => either(h, odd, fine())]
    };
    let colour = || {
        prop_oneof![
            6 => prop::sample::select(vec!["\"#ffffff\"", "\"#2040a0ff\"", "\"#102030\""]).prop_map(String::from),
            3 => prop::collection::vec(0.0f64..1.0, 3..5)
                .prop_map(|xs| format!("[{}]", xs.iter().map(|x| x.to_string()).collect::<Vec<_>>().join(","))),
            1 => either(
                h,
                prop::sample::select(vec!["\"#12\"", "\"red\"", "\"#gggggg\"", "[2, 0, 0]", "[]"])
                    .prop_map(String::from),
                Just("\"#000000\"".to_string()),
            ),
        ]
    };
    let text = || {
        prop_oneof![
            8 => "[ -~]{0,24}",
            1 => (0usize..3000).prop_map(|n| "W".repeat(n)),
            1 => any::<String>(),
        ]
    };
    let curve = (
        prop_oneof![
            12 => json_points_widths(h),
            1 => if !h { Just("\"knot_file\": \"k.csv\"").boxed() } else { prop::sample::select(vec![
                "\"knot_file\": \"k.csv\"", "\"knot_file\": \"missing.csv\"",
                "\"knot_file\": \"../../etc/passwd\"", "\"knot_file\": \"/dev/zero\"",
                "\"knot_file\": \"\"", "\"knot_file\": 3",
            ]).boxed() }
            .prop_map(|f| (f.to_string(), String::new())),
        ],
        prop::bool::weighted(0.1),
        maybe(if h { 0.7 } else { 1.0 }, spec_text(h)),
        prop::option::weighted(0.3, json_ends(h)),
        prop::option::weighted(0.3, colour()),
        prop::option::weighted(
            0.2,
            if h {
                json_number(h).boxed()
            } else {
                (0.25f64..8.0).prop_map(|w| w.to_string()).boxed()
            },
        ),
        prop::option::weighted(
            0.2,
            if h {
                prop::collection::vec(json_number(h), 0..6).boxed()
            } else {
                prop::sample::select(vec![2usize, 4]).prop_flat_map(|n| prop::collection::vec((0.5f64..9.0).prop_map(|d| d.to_string()), n)).boxed()
            },
        ),
        prop::option::weighted(0.3, text()),
        chance(if h { 0.03 } else { 0.0 }),
    )
        .prop_map(
            |((knots, widths), with_widths, basis, ends, colour, lw, dash, label, stray)| {
                // A knot file's entry has no widths of its own.
                let (knots, with_widths) = if knots.starts_with('[') {
                    (format!("\"knots\": {knots}"), with_widths)
                } else {
                    (knots, false)
                };
                object(
                    vec![
                        Some(knots),
                        with_widths.then(|| format!("\"widths\": {widths}")),
                        basis.map(|b| format!("\"basis\": {}", quoted(&b))),
                        ends,
                        colour.map(|c| format!("\"colour\": {c}")),
                        lw.map(|w| format!("\"line_width\": {w}")),
                        dash.map(|d| format!("\"dash\": [{}]", d.join(","))),
                        label.map(|l| format!("\"label\": {}", quoted(&l))),
                    ],
                    stray,
                )
            },
        );
    let shown = || prop::sample::select(vec!["\"knots\"", "\"polygon\"", "\"frame\""]);
    let show = prop_oneof![
        12 => shown(),
        1 => if h { prop::sample::select(vec!["\"axes\"", "1"]).boxed() } else { shown().boxed() },
    ];
    let panel = (
        prop::option::weighted(0.6, text()),
        prop::option::weighted(0.4, prop::collection::vec(show, 0..4)),
        prop::collection::vec(curve, 0..4),
        chance(if h { 0.03 } else { 0.0 }),
    )
        .prop_map(|(title, show, curves, stray)| {
            object(
                vec![
                    title.map(|t| format!("\"title\": {}", quoted(&t))),
                    show.map(|s| format!("\"show\": [{}]", s.join(","))),
                    Some(format!("\"curves\": [{}]", curves.join(", "))),
                ],
                stray,
            )
        });
    let ui_scale = prop_oneof![
        8 => (0.25f64..4.0).prop_map(|u| u.to_string()),
        1 => either(h, json_number(h), Just("8".to_string())),
    ];
    let tolerance = if h {
        json_number(h).boxed()
    } else {
        (0.05f64..2.0).prop_map(|t| t.to_string()).boxed()
    };
    let top = (
        (
            prop::option::weighted(0.5, size()),
            prop::option::weighted(0.5, size()),
            prop::option::weighted(0.3, colour()),
            prop::option::weighted(0.3, size()),
            prop::option::weighted(0.2, tolerance),
            prop::option::weighted(0.5, spec_text(h)),
        ),
        (
            prop::option::weighted(0.3, json_ends(h)),
            prop::option::weighted(
                0.2,
                either(h, size(), (1u32..5).prop_map(|c| c.to_string())),
            ),
            prop::option::weighted(0.2, ui_scale),
            prop::collection::vec(panel, if h { 0..5 } else { 1..5 }),
            chance(if h { 0.03 } else { 0.0 }),
        ),
    );
    top.prop_map(
        move |((w, ht, bg, samples, tolerance, basis), (ends, columns, ui, panels, stray))| {
            // A clean scene names a tolerance or samples, not both.
            let tolerance = tolerance.filter(|_| h || samples.is_none());
            object(
                vec![
                    w.map(|w| format!("\"width\": {w}")),
                    ht.map(|h| format!("\"height\": {h}")),
                    bg.map(|c| format!("\"background\": {c}")),
                    samples.map(|s| format!("\"samples\": {s}")),
                    tolerance.map(|t| format!("\"tolerance\": {t}")),
                    basis.map(|b| format!("\"basis\": {}", quoted(&b))),
                    ends,
                    columns.map(|c| format!("\"columns\": {c}")),
                    ui.map(|u| format!("\"ui_scale\": {u}")),
                    Some(format!("\"panels\": [{}]", panels.join(", "))),
                ],
                stray,
            )
        },
    )
    .prop_flat_map(move |t| damaged(t, h))
}

// ---------------------------------------------------------------------------------------------
// Strand files.

/// A USD-like strand file: strands of a few points, their counts (rarely wrong or near
/// `u64::MAX`), and perhaps widths (per point, per curve or one), normals, basis and wrap.
pub fn strand_text_of(h: bool) -> impl Strategy<Value = String> {
    let point = || {
        prop_oneof![
            16 => prop::collection::vec(json_number(h), 3..4),
            1 => prop::collection::vec(json_number(h), if h { 0..6 } else { 3..4 }),
        ]
        .prop_map(|xs| format!("[{}]", xs.join(",")))
    };
    let strands = prop::collection::vec(prop::collection::vec(point(), 1..10), 0..8);
    let wrong_count = prop::sample::select(vec![
        "18446744073709551615",
        "18446744073709551614",
        "9223372036854775808",
        "4294967296",
        "0",
        "-1",
        "1.5",
        "null",
        "1e20",
    ]);
    (
        strands,
        maybe(
            if h { 0.1 } else { 0.0 },
            (any::<prop::sample::Index>(), wrong_count),
        ),
        prop::option::weighted(
            0.3,
            (
                if h { 0u8..4 } else { 0..3 },
                json_number(h).prop_map(|w| w.trim_start_matches('-').to_string()),
            ),
        ),
        prop::option::weighted(0.2, chance(if h { 0.8 } else { 1.0 })),
        prop::option::weighted(
            0.2,
            prop::sample::select(if h {
                vec!["bspline", "catmullRom", "bezier", "linear", "x"]
            } else {
                vec!["bspline", "catmullRom", "bezier"]
            }),
        ),
        prop::option::weighted(
            0.2,
            prop::sample::select(if h {
                vec!["nonperiodic", "periodic", "pinned", "x"]
            } else {
                vec!["nonperiodic", "periodic", "pinned"]
            }),
        ),
        chance(if h { 0.03 } else { 0.0 }),
    )
        .prop_map(|(strands, wrong, widths, normals, basis, wrap, stray)| {
            let mut counts: Vec<String> = strands.iter().map(|s| s.len().to_string()).collect();
            if let (Some((i, w)), false) = (wrong, counts.is_empty()) {
                let i = i.index(counts.len());
                counts[i] = w.to_string();
            }
            let points: Vec<String> = strands.iter().flatten().cloned().collect();
            let widths = widths.map(|(how, w)| {
                let n = match how {
                    0 => points.len(),
                    1 => strands.len(),
                    2 => 1,
                    _ => points.len() + 1,
                };
                format!("\"widths\": [{}]", vec![w; n].join(","))
            });
            let normals = normals.map(|right| {
                let n = if right {
                    points.len()
                } else {
                    points.len() / 2
                };
                format!("\"normals\": [{}]", vec!["[0,1,0]"; n].join(","))
            });
            object(
                vec![
                    Some(format!("\"curveVertexCounts\": [{}]", counts.join(","))),
                    Some(format!("\"points\": [{}]", points.join(","))),
                    widths,
                    normals,
                    basis.map(|b| format!("\"basis\": \"{b}\"")),
                    wrap.map(|w| format!("\"wrap\": \"{w}\"")),
                ],
                stray,
            )
        })
        .prop_flat_map(move |t| damaged(t, h))
}

// ---------------------------------------------------------------------------------------------
// Each fuzzer's inputs: clean and hostile cases alike.

pub fn specs() -> impl Strategy<Value = String> {
    prop_oneof![spec_text(false), spec_text(true)]
}

pub fn csv_text() -> impl Strategy<Value = String> {
    prop_oneof![csv_text_of(false), csv_text_of(true)]
}

pub fn json_text() -> impl Strategy<Value = String> {
    prop_oneof![json_text_of(false), json_text_of(true)]
}

pub fn scene_text() -> impl Strategy<Value = String> {
    prop_oneof![scene_text_of(false), scene_text_of(true)]
}

pub fn strand_text() -> impl Strategy<Value = String> {
    prop_oneof![strand_text_of(false), strand_text_of(true)]
}
