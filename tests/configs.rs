//! Every shipped config loads, and invalid configs are rejected with a message that names the
//! file, the key path and what was expected.
//!
//! The invalid cases are built by editing the text of the shipped EN 50318 files, so each one
//! differs from a valid file by exactly one mistake.

use catenary::reference::en50318;
use catenary::rig::RigConfig;
use catenary::spec::{ConfigError, LineSpec, PantographSpec, RunSpec};
use std::fs;
use std::path::{Path, PathBuf};

/// The `configs/` directory of this package.
fn configs_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("configs")
}

/// Every `*.toml` file directly under `dir`, sorted.
fn toml_files(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("cannot list {}: {e}", dir.display()))
        .map(|entry| entry.expect("directory entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    files
}

#[test]
fn every_shipped_line_config_loads() {
    let files = toml_files(&configs_dir().join("lines"));
    assert!(!files.is_empty(), "no line configs found");
    for f in &files {
        let line = LineSpec::load(f).unwrap_or_else(|e| panic!("{e}"));
        assert!(line.span_count() >= 1, "{}", f.display());
    }
}

#[test]
fn every_shipped_pantograph_config_loads() {
    let files = toml_files(&configs_dir().join("pantographs"));
    assert!(!files.is_empty(), "no pantograph configs found");
    for f in &files {
        let p = PantographSpec::load(f).unwrap_or_else(|e| panic!("{e}"));
        assert!(p.dof_count() >= 1, "{}", f.display());
    }
}

/// Walks every subdirectory of `configs/`: the kinds this build knows (lines, pantographs, runs)
/// must load, files of other kinds (`rigs/`, `can/`, … as they appear) are skipped, not failed.
#[test]
fn every_config_of_a_known_kind_loads_and_others_are_skipped() {
    let mut loaded = 0;
    let mut skipped = Vec::new();
    let mut kinds: Vec<PathBuf> = fs::read_dir(configs_dir())
        .expect("configs/ exists")
        .map(|e| e.expect("directory entry").path())
        .filter(|p| p.is_dir())
        .collect();
    kinds.sort();
    for kind in kinds {
        let name = kind
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or_default()
            .to_string();
        for f in toml_files(&kind) {
            match name.as_str() {
                "lines" => {
                    LineSpec::load(&f).unwrap_or_else(|e| panic!("{e}"));
                    loaded += 1;
                }
                "pantographs" => {
                    PantographSpec::load(&f).unwrap_or_else(|e| panic!("{e}"));
                    loaded += 1;
                }
                "runs" => {
                    catenary::spec::RunSpec::load(&f).unwrap_or_else(|e| panic!("{e}"));
                    loaded += 1;
                }
                "emulate" => {
                    // Parsed and resolved: its run and rig load too.
                    let spec = catenary::emulator::config::EmulateSpec::load(&f)
                        .unwrap_or_else(|e| panic!("{e}"));
                    spec.resolve(&f).unwrap_or_else(|e| panic!("{e}"));
                    loaded += 1;
                }
                _ => skipped.push(f),
            }
        }
    }
    assert!(
        loaded >= 4,
        "expected at least the 4 shipped files, loaded {loaded}"
    );
    if !skipped.is_empty() {
        eprintln!(
            "skipped {} config file(s) of a kind this test does not know: {skipped:?}",
            skipped.len()
        );
    }
}

#[test]
fn shipped_en50318_files_equal_the_built_in_reference() {
    let dir = configs_dir();
    let line = LineSpec::load(&dir.join("lines/en50318-2018.toml")).expect("line loads");
    assert_eq!(line, en50318::line().expect("built-in line"));
    let pan =
        PantographSpec::load(&dir.join("pantographs/en50318-2018.toml")).expect("pantograph loads");
    assert_eq!(pan, en50318::pantograph().expect("built-in pantograph"));
}

/// Serialising a parsed spec and reading it back gives the same model (no key is lost or
/// renamed on the way).
#[test]
fn specs_round_trip_through_toml() {
    let spec: LineSpec = toml::from_str(en50318::LINE_TOML).expect("line spec");
    let text = toml::to_string(&spec).expect("serialise line spec");
    let again = LineSpec::parse(Path::new("roundtrip.toml"), &text).expect("re-parse line");
    assert_eq!(again, en50318::line().expect("built-in line"));

    let spec: PantographSpec = toml::from_str(en50318::PANTOGRAPH_TOML).expect("pantograph spec");
    let text = toml::to_string(&spec).expect("serialise pantograph spec");
    let again =
        PantographSpec::parse(Path::new("roundtrip.toml"), &text).expect("re-parse pantograph");
    assert_eq!(again, en50318::pantograph().expect("built-in pantograph"));
}

#[test]
fn a_missing_file_names_the_file() {
    let e =
        LineSpec::load(Path::new("configs/lines/does-not-exist.toml")).expect_err("missing file");
    let msg = e.to_string();
    assert!(
        msg.contains("does-not-exist.toml") && msg.contains("cannot read file"),
        "{msg}"
    );
}

// ---------------------------------------------------------------------------------------------
// Invalid configs
// ---------------------------------------------------------------------------------------------

/// Which file kind a case edits.
#[derive(Clone, Copy, Debug)]
enum Kind {
    Line,
    Pantograph,
    /// The EN 50318 double 320 km/h run, naming the built-in line and pantograph.
    Run,
    /// The reference rig, `configs/rigs/reference-rig.toml`.
    Rig,
}

/// The shipped reference rig.
const RIG_TOML: &str = include_str!("../configs/rigs/reference-rig.toml");

/// One invalid config: the edit made to the shipped EN 50318 text and the substrings its
/// message must contain (besides the file name).
struct Case {
    what: &'static str,
    kind: Kind,
    /// (exact text of the shipped file, its replacement); each `from` must occur exactly once.
    edits: &'static [(&'static str, &'static str)],
    /// Substrings of the Display message: the key path and the expectation.
    expect: &'static [&'static str],
}

/// Replaces the single occurrence of each `from` by its `to`.
fn edit(text: &str, edits: &[(&str, &str)]) -> String {
    let mut out = text.to_string();
    for (from, to) in edits {
        assert_eq!(
            out.matches(from).count(),
            1,
            "edit target `{from}` must occur exactly once"
        );
        out = out.replacen(from, to, 1);
    }
    out
}

/// The pantograph text with its `[[masses]]` tables replaced by `masses = []`.
fn pantograph_without_masses() -> String {
    let t = en50318::PANTOGRAPH_TOML;
    let first = t.find("[[masses]]").expect("masses tables");
    let uplift = t.find("[static_uplift]").expect("uplift table");
    format!("{}masses = []\n\n{}", &t[..first], &t[uplift..])
}

const FILE: &str = "bad.toml";

const CASES: &[Case] = &[
    // --- deserialisation errors (serde / toml) ---------------------------------------------
    // The dotted key path and the line are asserted by `parse_errors_name_the_dotted_key_path`
    // and `parse_error_line_is_the_line_of_the_key`.
    Case {
        what: "unknown key",
        kind: Kind::Line,
        edits: &[(
            "tension_n = 22000.0",
            "tension_n = 22000.0\ncolour = \"red\"",
        )],
        expect: &["unknown field `colour`", "expected one of `tension_n`"],
    },
    Case {
        what: "missing key",
        kind: Kind::Line,
        edits: &[("line_density_kg_per_m = 1.08 ", "# removed ")],
        expect: &["missing field `line_density_kg_per_m`"],
    },
    Case {
        what: "wrong type",
        kind: Kind::Line,
        edits: &[("tension_n = 16000.0", "tension_n = \"16 kN\"")],
        expect: &["line 17", "invalid type: string \"16 kN\", expected f64"],
    },
    Case {
        what: "unknown enum value",
        kind: Kind::Line,
        edits: &[("static_load = \"no_load\"", "static_load = \"floating\"")],
        expect: &[
            "unknown variant `floating`",
            "expected `no_load` or `holds_design_height`",
        ],
    },
    // --- validation errors --------------------------------------------------------------------
    Case {
        what: "negative tension",
        kind: Kind::Line,
        edits: &[("tension_n = 16000.0", "tension_n = -16000.0")],
        expect: &[
            "key `messenger_wire.tension_n`",
            "expected a finite number > 0, found -16000",
        ],
    },
    Case {
        what: "schema_version 2",
        kind: Kind::Line,
        edits: &[("schema_version = 1", "schema_version = 2")],
        expect: &[
            "key `schema_version`",
            "expected 1 (the version this build reads), found 2",
        ],
    },
    Case {
        what: "pre-sag count does not match the droppers",
        kind: Kind::Line,
        edits: &[("0.02406, 0.0]", "0.02406]")],
        expect: &[
            "key `droppers.presag_m`",
            "expected one pre-sag per dropper (9 values), found 8",
        ],
    },
    Case {
        what: "dropper positions not increasing",
        kind: Kind::Line,
        edits: &[("[4.5, 10.25, 16.0,", "[4.5, 16.0, 10.25,")],
        expect: &[
            "key `droppers.positions_m[2]`",
            "expected positions in increasing order, found 10.25 after 16",
        ],
    },
    Case {
        what: "dropper beyond the span",
        kind: Kind::Line,
        edits: &[("44.75, 50.5]", "44.75, 56.0]")],
        expect: &[
            "key `droppers.positions_m[8]`",
            "expected a position inside the shortest span (< 55 m), found 56",
        ],
    },
    Case {
        what: "pre-sag larger than the encumbrance",
        kind: Kind::Line,
        edits: &[("0.04125, 0.05156, 0.055,", "0.04125, 0.05156, 1.5,")],
        expect: &[
            "key `droppers.presag_m[4]`",
            "expected a pre-sag smaller than the encumbrance (1.2 m), found 1.5",
        ],
    },
    Case {
        what: "both dropper stiffness forms",
        kind: Kind::Line,
        edits: &[(
            "axial_stiffness_n = 2.0e5",
            "axial_stiffness_n = 2.0e5\nstiffness_n_per_m = 2.0e5",
        )],
        expect: &[
            "key `droppers`",
            "expected exactly one of `axial_stiffness_n` (EA) or `stiffness_n_per_m`",
        ],
    },
    Case {
        what: "neither dropper stiffness form",
        kind: Kind::Line,
        edits: &[("axial_stiffness_n = 2.0e5", "# no stiffness")],
        expect: &[
            "key `droppers`",
            "expected exactly one of `axial_stiffness_n` (EA) or `stiffness_n_per_m`",
        ],
    },
    Case {
        what: "span count 0",
        kind: Kind::Line,
        edits: &[("count = 20", "count = 0")],
        expect: &["key `spans.count`", "expected at least 1 span, found 0"],
    },
    Case {
        what: "span count and explicit lengths together",
        kind: Kind::Line,
        edits: &[("count = 20", "count = 20\nlengths_m = [55.0, 55.0]")],
        expect: &[
            "key `spans`",
            "expected either `count` and `length_m`, or `lengths_m` alone",
        ],
    },
    Case {
        what: "element longer than the span",
        kind: Kind::Line,
        edits: &[(
            "target_element_length_m = 0.25",
            "target_element_length_m = 60.0",
        )],
        expect: &[
            "key `mesh.target_element_length_m`",
            "expected at most the shortest span (55 m), found 60",
        ],
    },
    Case {
        what: "zero messenger-support stiffness",
        kind: Kind::Line,
        edits: &[("stiffness_n_per_m = 5.0e5", "stiffness_n_per_m = 0.0")],
        expect: &[
            "key `messenger_support.stiffness_n_per_m`",
            "expected a finite number > 0, found 0",
        ],
    },
    Case {
        what: "unknown applied_to mass",
        kind: Kind::Pantograph,
        edits: &[("applied_to = \"lower_frame\"", "applied_to = \"pan_head\"")],
        expect: &[
            "key `static_uplift.applied_to`",
            "expected one of the mass names [\"head\", \"upper_frame\", \"lower_frame\"], found `pan_head`",
        ],
    },
    Case {
        what: "a zero spring above the lowest mass",
        kind: Kind::Pantograph,
        edits: &[(
            "stiffness_below_n_per_m = 7000.0",
            "stiffness_below_n_per_m = 0.0",
        )],
        expect: &[
            "key `masses[0].stiffness_below_n_per_m`",
            "expected a finite number > 0, found 0",
        ],
    },
    Case {
        what: "duplicated mass name",
        kind: Kind::Pantograph,
        edits: &[("name = \"upper_frame\"", "name = \"head\"")],
        expect: &[
            "key `masses[1].name`",
            "expected a unique name, `head` appears twice",
        ],
    },
    Case {
        what: "uplift with both forms",
        kind: Kind::Pantograph,
        edits: &[("a_n = 70.0", "constant_n = 70.0\na_n = 70.0")],
        expect: &[
            "key `static_uplift`",
            "expected either `constant_n` alone, or `a_n` and `b_n_per_kmh2` together",
        ],
    },
    Case {
        what: "uplift with half of the speed law",
        kind: Kind::Pantograph,
        edits: &[("b_n_per_kmh2 = 0.00097", "# no b")],
        expect: &[
            "key `static_uplift`",
            "expected either `constant_n` alone, or `a_n` and `b_n_per_kmh2` together",
        ],
    },
    Case {
        what: "zero mass",
        kind: Kind::Pantograph,
        edits: &[("mass_kg = 9.0 ", "mass_kg = 0.0 ")],
        expect: &[
            "key `masses[1].mass_kg`",
            "expected a finite number > 0, found 0",
        ],
    },
    Case {
        what: "pantograph schema_version 2",
        kind: Kind::Pantograph,
        edits: &[("schema_version = 1", "schema_version = 2")],
        expect: &[
            "key `schema_version`",
            "expected 1 (the version this build reads), found 2",
        ],
    },
    // --- runs -------------------------------------------------------------------------------
    Case {
        what: "run: unknown key",
        kind: Kind::Run,
        edits: &[("speed_kmh = 320.0", "speed_khm = 320.0")],
        expect: &[
            "unknown field `speed_khm`",
            "expected one of `schema_version`",
        ],
    },
    Case {
        what: "run: schema_version 2",
        kind: Kind::Run,
        edits: &[("schema_version = 1", "schema_version = 2")],
        expect: &[
            "key `schema_version`",
            "expected 1 (the version this build reads), found 2",
        ],
    },
    Case {
        what: "run: negative speed",
        kind: Kind::Run,
        edits: &[("speed_kmh = 320.0", "speed_kmh = -320.0")],
        expect: &[
            "key `speed_kmh`",
            "expected a finite number > 0, found -320",
        ],
    },
    Case {
        what: "run: speed above the contact wire's wave speed",
        kind: Kind::Run,
        edits: &[("speed_kmh = 320.0", "speed_kmh = 500.0")],
        expect: &[
            "key `speed_kmh`",
            "expected a speed below the contact-wire wave speed (459.6 km/h), found 500",
        ],
    },
    Case {
        what: "run: negative spacing",
        kind: Kind::Run,
        edits: &[("behind_leading_m = 200.0", "behind_leading_m = -200.0")],
        expect: &[
            "key `pantographs[1].behind_leading_m`",
            "expected a finite number >= 0, found -200",
        ],
    },
    Case {
        what: "run: the first pantograph is not the leading one",
        kind: Kind::Run,
        edits: &[
            ("behind_leading_m = 0.0", "behind_leading_m = 200.0"),
            ("behind_leading_m = 200.0 ", "behind_leading_m = 0.0 "),
        ],
        expect: &[
            "key `pantographs[0].behind_leading_m`",
            "expected 0 (the first pantograph is the leading one), found 200",
        ],
    },
    Case {
        what: "run: two pantographs at one place",
        kind: Kind::Run,
        edits: &[("behind_leading_m = 200.0", "behind_leading_m = 0.5")],
        expect: &[
            "key `pantographs[1].behind_leading_m`",
            "expected a position at least 1 m from every other pantograph's, found 0.5 m behind, 0.5 m from pantographs[0]",
        ],
    },
    Case {
        what: "run: section reversed",
        kind: Kind::Run,
        edits: &[("last_support = 15", "last_support = 5")],
        expect: &[
            "key `section`",
            "expected 0 <= first_support < last_support <= 20 (the line's supports), found 7 and 5",
        ],
    },
    Case {
        what: "run: section beyond the line",
        kind: Kind::Run,
        edits: &[("last_support = 15", "last_support = 21")],
        expect: &[
            "key `section`",
            "expected 0 <= first_support < last_support <= 20 (the line's supports), found 7 and 21",
        ],
    },
    Case {
        what: "run: the leading pantograph would leave the line",
        kind: Kind::Run,
        edits: &[("last_support = 15", "last_support = 19")],
        expect: &[
            "key `section.last_support`",
            "expected the leading pantograph to stay on the line: it would reach 1275.0 m of a 1100.0 m line",
        ],
    },
    Case {
        what: "run: trailing start inside the section",
        kind: Kind::Run,
        edits: &[("[simulation]", "[simulation]\ntrailing_start_m = 400.0")],
        expect: &[
            "key `simulation.trailing_start_m`",
            "expected a start before the section (385.0 m), found 400.0 m",
        ],
    },
    Case {
        what: "run: the leading pantograph starts inside the section",
        kind: Kind::Run,
        edits: &[("[simulation]", "[simulation]\ntrailing_start_m = 200.0")],
        expect: &[
            "key `section.first_support`",
            "expected every pantograph to start before the section (385.0 m): the leading one starts at 400.0 m, 200.0 m ahead of the trailing one's start at 200.0 m",
        ],
    },
    Case {
        what: "run: the section starts before the default trailing start",
        kind: Kind::Run,
        edits: &[("first_support = 7", "first_support = 0")],
        expect: &[
            "key `section.first_support`",
            "expected a section that starts after the trailing pantograph's default start (one span, 55.0 m), found support 0 at 0.0 m",
        ],
    },
    Case {
        what: "run: an empty line path",
        kind: Kind::Run,
        edits: &[("line = \"../lines/en50318-2018.toml\"", "line = \"\"")],
        expect: &[
            "key `line`",
            "expected the path of a file, found an empty string",
        ],
    },
    Case {
        what: "run: a line file that does not exist",
        kind: Kind::Run,
        edits: &[(
            "line = \"../lines/en50318-2018.toml\"",
            "line = \"../lines/missing.toml\"",
        )],
        expect: &[
            "key `line`",
            "cannot read the file it names",
            "missing.toml",
        ],
    },
    Case {
        what: "run: zero time step",
        kind: Kind::Run,
        edits: &[("time_step_s = 0.0005", "time_step_s = 0.0")],
        expect: &[
            "key `simulation.time_step_s`",
            "expected a finite number > 0, found 0",
        ],
    },
    Case {
        what: "run: a time step too long for the 20 Hz statistics",
        kind: Kind::Run,
        edits: &[("time_step_s = 0.0005", "time_step_s = 0.1")],
        expect: &[
            "key `simulation.time_step_s`",
            "expected at most 0.01 s (the 20 Hz statistics need 100 samples per second), found 0.1",
        ],
    },
    Case {
        what: "run: too many steps (a crawling train)",
        kind: Kind::Run,
        edits: &[("speed_kmh = 320.0", "speed_kmh = 1e-6")],
        expect: &[
            "key `simulation.time_step_s`",
            "expected at most 10000000 steps",
            "at 0.000001 km/h",
        ],
    },
    Case {
        what: "run: an element longer than a span",
        kind: Kind::Run,
        edits: &[("[simulation]", "[simulation]\nelement_length_m = 100.0")],
        expect: &[
            "key `simulation.element_length_m`",
            "expected at most the shortest span (55 m), found 100",
        ],
    },
    Case {
        what: "run: no active-set iteration",
        kind: Kind::Run,
        edits: &[("[simulation]", "[simulation]\nmax_iterations = 0")],
        expect: &[
            "key `simulation.max_iterations`",
            "expected at least 1 active-set iteration per step, found 0",
        ],
    },
    Case {
        what: "run: Newmark gamma below 0.5",
        kind: Kind::Run,
        edits: &[("newmark_gamma = 0.5", "newmark_gamma = 0.4")],
        expect: &[
            "key `simulation.newmark_gamma`",
            "expected 0.5 <= gamma <= 1, found 0.4",
        ],
    },
    Case {
        what: "run: zero element length",
        kind: Kind::Run,
        edits: &[("[simulation]", "[simulation]\nelement_length_m = 0.0")],
        expect: &[
            "key `simulation.element_length_m`",
            "expected a finite number > 0, found 0",
        ],
    },
    // --- plausible ranges (catenary::spec::plausible): one value off by orders of magnitude ---
    Case {
        what: "plausible: a wire tension of 1e300 N",
        kind: Kind::Line,
        edits: &[("tension_n = 22000.0", "tension_n = 1e300")],
        expect: &[
            "key `contact_wire.tension_n`",
            "expected a wire tension between 1 and 1e6 N, found 1e300",
        ],
    },
    Case {
        what: "plausible: a span of 10^9 m",
        kind: Kind::Line,
        edits: &[("length_m = 55.0", "length_m = 1e9")],
        expect: &[
            "key `spans.length_m`",
            "expected a span length between 1 and 1000 m, found 1e9",
        ],
    },
    Case {
        what: "plausible: a trillion spans (refused before they are allocated)",
        kind: Kind::Line,
        edits: &[("count = 20", "count = 1000000000000")],
        expect: &[
            "key `spans.count`",
            "expected a number of spans between 1 and 10000, found 1e12",
        ],
    },
    Case {
        what: "plausible: a contact wire of 1350 kg/m",
        kind: Kind::Line,
        edits: &[(
            "line_density_kg_per_m = 1.35",
            "line_density_kg_per_m = 1350.0",
        )],
        expect: &[
            "key `contact_wire.line_density_kg_per_m`",
            "expected a mass per length between 0.01 and 100 kg/m, found 1350",
        ],
    },
    Case {
        what: "plausible: a messenger EA of 1e15 N",
        kind: Kind::Line,
        edits: &[("axial_stiffness_n = 1.164e7", "axial_stiffness_n = 1e15")],
        expect: &[
            "key `messenger_wire.axial_stiffness_n`",
            "expected an axial stiffness EA between 10000 and 1e10 N, found 1e15",
        ],
    },
    Case {
        what: "plausible: a contact-wire EI of a girder",
        kind: Kind::Line,
        edits: &[(
            "bending_stiffness_n_m2 = 195.0",
            "bending_stiffness_n_m2 = 1.95e7",
        )],
        expect: &[
            "key `contact_wire.bending_stiffness_n_m2`",
            "expected a bending stiffness EI between 0 and 1e5 N·m², found 1.95e7",
        ],
    },
    Case {
        what: "plausible: droppers 5 cm apart (the spacing printed without binary noise)",
        kind: Kind::Line,
        edits: &[("[4.5, 10.25, 16.0,", "[4.5, 4.55, 16.0,")],
        expect: &[
            "key `droppers.positions_m[1]`",
            "expected a dropper spacing between 0.1 and 1000 m from the previous dropper, found 0.05 (4.55 after 4.5)",
        ],
    },
    Case {
        what: "plausible: a dropper EA of 2e12 N",
        kind: Kind::Line,
        edits: &[("axial_stiffness_n = 2.0e5", "axial_stiffness_n = 2.0e12")],
        expect: &[
            "key `droppers.axial_stiffness_n`",
            "expected a dropper axial stiffness EA between 1000 and 1e9 N, found 2e12",
        ],
    },
    Case {
        what: "plausible: a clamp of 165 kg",
        kind: Kind::Line,
        edits: &[(
            "clamp_mass_contact_kg = 0.165",
            "clamp_mass_contact_kg = 165.0",
        )],
        expect: &[
            "key `droppers.clamp_mass_contact_kg`",
            "expected a clamp mass between 0 and 10 kg, found 165",
        ],
    },
    Case {
        what: "plausible: a steady arm of 1 t",
        kind: Kind::Line,
        edits: &[(
            "line_density_kg_per_m = 0.739",
            "line_density_kg_per_m = 739.0",
        )],
        expect: &[
            "key `steady_arm.line_density_kg_per_m`",
            "expected a steady-arm mass per length between 0 and 100 kg/m, found 739",
        ],
    },
    Case {
        what: "plausible: a steady-arm damper of 1e9 N·s/m",
        kind: Kind::Line,
        edits: &[(
            "vertical_damping_n_s_per_m = 0.0",
            "vertical_damping_n_s_per_m = 1e9",
        )],
        expect: &[
            "key `steady_arm.vertical_damping_n_s_per_m`",
            "expected a support damping between 0 and 1e5 N·s/m, found 1e9",
        ],
    },
    Case {
        what: "plausible: a messenger support of 1e15 N/m",
        kind: Kind::Line,
        edits: &[("stiffness_n_per_m = 5.0e5", "stiffness_n_per_m = 1e15")],
        expect: &[
            "key `messenger_support.stiffness_n_per_m`",
            "expected a support stiffness between 0 and 1e10 N/m, found 1e15",
        ],
    },
    Case {
        what: "plausible: an encumbrance of 120 m",
        kind: Kind::Line,
        edits: &[("encumbrance_m = 1.2", "encumbrance_m = 120.0")],
        expect: &[
            "key `geometry.encumbrance_m`",
            "expected an encumbrance between 0.1 and 10 m, found 120",
        ],
    },
    Case {
        what: "plausible: a stagger of 20 m",
        kind: Kind::Line,
        edits: &[("stagger_m = 0.2", "stagger_m = 20.0")],
        expect: &[
            "key `geometry.stagger_m`",
            "expected a stagger between 0 and 2 m, found 20",
        ],
    },
    Case {
        what: "plausible: a contact wire 530 m above rail",
        kind: Kind::Line,
        edits: &[(
            "contact_wire_height_m = 5.3",
            "contact_wire_height_m = 530.0",
        )],
        expect: &[
            "key `geometry.contact_wire_height_m`",
            "expected a height above rail between 0 and 20 m, found 530",
        ],
    },
    Case {
        what: "plausible: a Rayleigh beta of 0.5 s",
        kind: Kind::Line,
        edits: &[("rayleigh_beta_s = 1.0e-4", "rayleigh_beta_s = 0.5")],
        expect: &[
            "key `damping.rayleigh_beta_s`",
            "expected a Rayleigh beta between 0 and 0.01 s, found 0.5",
        ],
    },
    Case {
        what: "plausible: a Rayleigh alpha of 125 1/s",
        kind: Kind::Line,
        edits: &[(
            "rayleigh_alpha_per_s = 0.0125",
            "rayleigh_alpha_per_s = 125.0",
        )],
        expect: &[
            "key `damping.rayleigh_alpha_per_s`",
            "expected a Rayleigh alpha between 0 and 10 1/s, found 125",
        ],
    },
    Case {
        what: "plausible: 10 µm elements",
        kind: Kind::Line,
        edits: &[(
            "target_element_length_m = 0.25",
            "target_element_length_m = 1e-5",
        )],
        expect: &[
            "key `mesh.target_element_length_m`",
            "expected an element length between 0.001 and 10 m, found 1e-5",
        ],
    },
    Case {
        what: "plausible: a pantograph mass of 9000 t",
        kind: Kind::Pantograph,
        edits: &[("mass_kg = 9.0 ", "mass_kg = 9.0e6 ")],
        expect: &[
            "key `masses[1].mass_kg`",
            "expected a pantograph mass between 0.01 and 1000 kg, found 9e6",
        ],
    },
    Case {
        what: "plausible: a pantograph spring of 7e9 N/m",
        kind: Kind::Pantograph,
        edits: &[(
            "stiffness_below_n_per_m = 7000.0",
            "stiffness_below_n_per_m = 7.0e9",
        )],
        expect: &[
            "key `masses[0].stiffness_below_n_per_m`",
            "expected a pantograph stiffness between 0 and 1e7 N/m, found 7e9",
        ],
    },
    Case {
        what: "plausible: a pantograph damper of 4.5e7 N·s/m",
        kind: Kind::Pantograph,
        edits: &[(
            "damping_below_n_s_per_m = 45.0",
            "damping_below_n_s_per_m = 4.5e7",
        )],
        expect: &[
            "key `masses[0].damping_below_n_s_per_m`",
            "expected a pantograph damping between 0 and 1e5 N·s/m, found 4.5e7",
        ],
    },
    Case {
        what: "plausible: an aerodynamic coefficient of 50",
        kind: Kind::Pantograph,
        edits: &[(
            "damping_below_n_s_per_m = 45.0",
            "damping_below_n_s_per_m = 45.0\naero_coefficient_n_s2_per_m2 = 50.0",
        )],
        expect: &[
            "key `masses[0].aero_coefficient_n_s2_per_m2`",
            "expected an aerodynamic coefficient between -1 and 1 N·s²/m², found 50",
        ],
    },
    Case {
        what: "plausible: a contact stiffness of 5e12 N/m",
        kind: Kind::Pantograph,
        edits: &[(
            "contact_stiffness_n_per_m = 50000.0",
            "contact_stiffness_n_per_m = 5.0e12",
        )],
        expect: &[
            "key `contact_stiffness_n_per_m`",
            "expected a contact stiffness between 1000 and 1e8 N/m, found 5e12",
        ],
    },
    Case {
        what: "plausible: a static uplift of 70 kN",
        kind: Kind::Pantograph,
        edits: &[("a_n = 70.0", "a_n = 7.0e4")],
        expect: &[
            "key `static_uplift.a_n`",
            "expected an uplift force between -1000 and 1000 N, found 70000",
        ],
    },
    Case {
        what: "plausible: an uplift speed coefficient of 9.7",
        kind: Kind::Pantograph,
        edits: &[("b_n_per_kmh2 = 0.00097", "b_n_per_kmh2 = 9.7")],
        expect: &[
            "key `static_uplift.b_n_per_kmh2`",
            "expected an uplift speed coefficient between -0.1 and 0.1 N/(km/h)², found 9.7",
        ],
    },
    Case {
        what: "plausible: a train at 10 000 km/h",
        kind: Kind::Run,
        edits: &[("speed_kmh = 320.0", "speed_kmh = 1.0e4")],
        expect: &[
            "key `speed_kmh`",
            "expected a train speed between 0 and 720 km/h, found 10000",
        ],
    },
    Case {
        what: "plausible: a pantograph 20 000 km behind",
        kind: Kind::Run,
        edits: &[("behind_leading_m = 200.0", "behind_leading_m = 2.0e7")],
        expect: &[
            "key `pantographs[1].behind_leading_m`",
            "expected a distance behind the leading pantograph between 0 and 5000 m, found 2e7",
        ],
    },
    Case {
        what: "plausible: a run with 10 µm elements",
        kind: Kind::Run,
        edits: &[("[simulation]", "[simulation]\nelement_length_m = 1e-5")],
        expect: &[
            "key `simulation.element_length_m`",
            "expected an element length between 0.001 and 10 m, found 1e-5",
        ],
    },
    Case {
        what: "plausible: a rig stroke up to 500 m",
        kind: Kind::Rig,
        edits: &[("stroke_max_m = 5.6 ", "stroke_max_m = 500.0 ")],
        expect: &[
            "key `stroke_max_m`",
            "expected a height above rail between 0 and 20 m, found 500",
        ],
    },
    Case {
        what: "plausible: a rig at 10 km/s",
        kind: Kind::Rig,
        edits: &[("max_velocity_mps = 1.0 ", "max_velocity_mps = 1e4 ")],
        expect: &[
            "key `max_velocity_mps`",
            "expected an actuator velocity between 0.001 and 100 m/s, found 10000",
        ],
    },
    Case {
        what: "plausible: a rig at 1e9 m/s²",
        kind: Kind::Rig,
        edits: &[(
            "max_acceleration_mps2 = 200.0 ",
            "max_acceleration_mps2 = 1e9 ",
        )],
        expect: &[
            "key `max_acceleration_mps2`",
            "expected an actuator acceleration between 0.1 and 1e5 m/s², found 1e9",
        ],
    },
    Case {
        what: "plausible: a rig force of 1 GN",
        kind: Kind::Rig,
        edits: &[("max_force_n = 1000.0 ", "max_force_n = 1e9 ")],
        expect: &[
            "key `max_force_n`",
            "expected an actuator force between 1 and 1e6 N, found 1e9",
        ],
    },
    Case {
        what: "plausible: an interface mass of 10 t",
        kind: Kind::Rig,
        edits: &[("interface_mass_kg = 1.0 ", "interface_mass_kg = 1e4 ")],
        expect: &[
            "key `interface_mass_kg`",
            "expected an interface mass between 0 and 100 kg, found 10000",
        ],
    },
    Case {
        what: "plausible: a load-cell noise of 100 kN",
        kind: Kind::Rig,
        edits: &[(
            "load_cell_noise_std_n = 0.5 ",
            "load_cell_noise_std_n = 1e5 ",
        )],
        expect: &[
            "key `load_cell_noise_std_n`",
            "expected a load-cell noise between 0 and 100 N, found 1e5",
        ],
    },
    Case {
        what: "plausible: a rig contact stiffness of 1e12 N/m",
        kind: Kind::Rig,
        edits: &[(
            "noise_seed = 1 ",
            "contact_stiffness_n_per_m = 1e12\nnoise_seed = 1 ",
        )],
        expect: &[
            "key `contact_stiffness_n_per_m`",
            "expected a contact stiffness between 1000 and 1e8 N/m, found 1e12",
        ],
    },
    Case {
        what: "plausible: an actuator bandwidth of 1 GHz",
        kind: Kind::Rig,
        edits: &[("bandwidth_hz = 40.0 ", "bandwidth_hz = 1e9 ")],
        expect: &[
            "key `actuator.bandwidth_hz`",
            "expected an actuator bandwidth between 0.1 and 1e5 Hz, found 1e9",
        ],
    },
    Case {
        what: "plausible: an actuator damping ratio of 1000",
        kind: Kind::Rig,
        edits: &[("damping_ratio = 0.7 ", "damping_ratio = 1000.0 ")],
        expect: &[
            "key `actuator.damping_ratio`",
            "expected an actuator damping ratio between 0.01 and 10, found 1000",
        ],
    },
];

/// The EN 50318 line and pantograph a run names, from the texts built into the library.
fn built_in_file(path: &Path) -> Result<String, ConfigError> {
    let name = path.to_string_lossy();
    if name.ends_with("lines/en50318-2018.toml") {
        Ok(en50318::LINE_TOML.to_string())
    } else if name.ends_with("pantographs/en50318-2018.toml") {
        Ok(en50318::PANTOGRAPH_TOML.to_string())
    } else if name.ends_with("lines/missing.toml") {
        // As the reader of files on disk says it.
        Err(ConfigError::new(
            path,
            "",
            "cannot read file: No such file or directory (os error 2)",
        ))
    } else {
        panic!("the run names an unexpected file: {name}")
    }
}

/// The shipped text a case of `kind` edits.
fn shipped_text(kind: Kind) -> &'static str {
    match kind {
        Kind::Line => en50318::LINE_TOML,
        Kind::Pantograph => en50318::PANTOGRAPH_TOML,
        Kind::Run => en50318::CASES[3].1,
        Kind::Rig => RIG_TOML,
    }
}

/// Parses `text` as `kind` from `bad.toml` and returns the error message.
fn error_message(kind: Kind, text: &str) -> Result<String, String> {
    let path = Path::new(FILE);
    match kind {
        Kind::Line => LineSpec::parse(path, text).map(|_| ()),
        Kind::Pantograph => PantographSpec::parse(path, text).map(|_| ()),
        Kind::Run => RunSpec::parse_with(path, text, &built_in_file).map(|_| ()),
        Kind::Rig => RigConfig::parse(path, text).map(|_| ()),
    }
    .map_or_else(|e| Ok(e.to_string()), |()| Err("accepted".to_string()))
}

#[test]
fn invalid_configs_are_rejected_naming_file_key_and_expectation() {
    assert!(CASES.len() >= 12);
    let mut failures = Vec::new();
    for case in CASES {
        let text = edit(shipped_text(case.kind), case.edits);
        match error_message(case.kind, &text) {
            Err(_) => failures.push(format!("{}: the invalid config was accepted", case.what)),
            Ok(msg) => {
                if !msg.starts_with(FILE) {
                    failures.push(format!(
                        "{}: message does not start with the file name: {msg}",
                        case.what
                    ));
                }
                for want in case.expect {
                    if !msg.contains(want) {
                        failures.push(format!("{}: `{want}` not in: {msg}", case.what));
                    }
                }
            }
        }
    }
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

#[test]
fn empty_masses_are_rejected() {
    let msg = error_message(Kind::Pantograph, &pantograph_without_masses()).expect("rejected");
    assert!(msg.starts_with(FILE), "{msg}");
    assert!(
        msg.contains("key `masses`: expected at least one mass (the head)"),
        "{msg}"
    );
}

#[test]
fn the_unedited_texts_are_valid() {
    // Guards the table above: each case fails because of its edit, not because of the base.
    assert!(LineSpec::parse(Path::new(FILE), en50318::LINE_TOML).is_ok());
    assert!(PantographSpec::parse(Path::new(FILE), en50318::PANTOGRAPH_TOML).is_ok());
    assert_eq!(en50318::CASES[3].0, "double_320");
    let run = RunSpec::parse_with(Path::new(FILE), shipped_text(Kind::Run), &built_in_file)
        .expect("the double 320 km/h run");
    assert_eq!(run.pantographs.len(), 2);
    assert!(RigConfig::parse(Path::new(FILE), RIG_TOML).is_ok());
}

/// Regression: errors raised while deserialising (unknown key, missing key, wrong type) once
/// carried an empty key path, naming the field and the line but not the table (`colour`
/// under `[contact_wire]` was not reported as `contact_wire.colour`).
#[test]
fn parse_errors_name_the_dotted_key_path() {
    let cases: [(&[(&str, &str)], &str); 3] = [
        (
            &[(
                "tension_n = 22000.0",
                "tension_n = 22000.0\ncolour = \"red\"",
            )],
            "key `contact_wire.colour`",
        ),
        (
            &[("line_density_kg_per_m = 1.08 ", "# removed ")],
            "key `messenger_wire.line_density_kg_per_m`",
        ),
        (
            &[("tension_n = 16000.0", "tension_n = \"16 kN\"")],
            "key `messenger_wire.tension_n`",
        ),
    ];
    for (edits, want) in cases {
        let msg = error_message(Kind::Line, &edit(en50318::LINE_TOML, edits)).expect("rejected");
        assert!(msg.contains(want), "`{want}` not in: {msg}");
    }
}

/// Regression: the line of an error once came out one short when the error's span started at
/// the beginning of a line (an unknown key on line 12 was reported on line 11).
#[test]
fn parse_error_line_is_the_line_of_the_key() {
    let text = edit(
        en50318::LINE_TOML,
        &[(
            "tension_n = 22000.0",
            "tension_n = 22000.0\ncolour = \"red\"",
        )],
    );
    assert_eq!(
        text.lines().position(|l| l.starts_with("colour")),
        Some(11),
        "0-based line 11 is line 12"
    );
    let msg = error_message(Kind::Line, &text).expect("rejected");
    assert!(msg.contains("line 12: unknown field `colour`"), "{msg}");
}

/// The checks added for new runs (the running time on the line, the arming time, `invert_lag`
/// with displacement-in) do not stop a recording made before them from replaying: a replay
/// resolves with `resolve_with` alone.
#[test]
fn a_recorded_spec_is_not_held_to_the_checks_of_a_new_run() {
    use catenary::emulator::config::EmulateSpec;
    let file = Path::new("recorded.toml");
    for extra in [
        "duration_s = 20.0",
        "arm_cycles = 200000",
        "causality = \"displacement_in\"\n[compensation]\ninvert_lag = true",
    ] {
        let spec = EmulateSpec::parse(file, &format!("schema_version = 1\n{extra}\n")).unwrap();
        assert!(spec.resolve(file).is_err(), "{extra}: a new run is refused");
        let no_file = |p: &Path| -> Result<String, ConfigError> {
            panic!("the built-in run reads no file, asked for {}", p.display())
        };
        assert!(
            spec.resolve_with(file, &no_file).is_ok(),
            "{extra}: a recording replays"
        );
    }
}

/// The supervisor's created-power check: a negative limit or an empty window is refused with
/// the file and the key; 0 turns the check off.
#[test]
fn the_created_power_limit_is_checked_and_zero_turns_it_off() {
    use catenary::emulator::config::EmulateSpec;
    let file = Path::new("power.toml");
    let parse = |supervisor: &str| {
        let text = format!("schema_version = 1\n[supervisor]\n{supervisor}\n");
        EmulateSpec::parse(file, &text).and_then(|s| s.resolve(file).map(|_| s))
    };
    for (line, want) in [
        (
            "max_created_power_w = -1.0",
            "supervisor.max_created_power_w = -1",
        ),
        (
            "created_power_window_s = 0.0",
            "supervisor.created_power_window_s = 0",
        ),
    ] {
        let msg = parse(line).expect_err(line).to_string();
        assert!(msg.contains("power.toml") && msg.contains(want), "{msg}");
    }
    let off = parse("max_created_power_w = 0.0").expect("0 disables");
    assert_eq!(off.supervisor.max_created_power_w, 0.0);
    let default = parse("").expect("default");
    assert!(default.supervisor.max_created_power_w > 0.0);
}

#[test]
fn emulation_values_outside_the_rig_or_without_meaning_are_refused() {
    use catenary::emulator::config::EmulateSpec;
    let file = Path::new("emulate.toml");
    let resolve = |text: &str| {
        let text = format!("schema_version = 1\n{text}\n");
        EmulateSpec::parse(file, &text).and_then(|s| s.resolve(file).map(|_| ()))
    };
    // The reference rig: stroke 5.0–5.6 m, 1 m/s, 200 m/s², 1000 N.
    let limits = |edit: &str| {
        let mut keys = vec![
            "cw_height_min_m = 5.0",
            "cw_height_max_m = 5.6",
            "velocity_max_mps = 1.0",
            "acceleration_max_mps2 = 200.0",
            "force_max_n = 1000.0",
            "force_rate_max_n_per_s = 2e5",
        ];
        let key = edit.split('=').next().unwrap().trim();
        keys.retain(|k| !k.starts_with(key));
        keys.push(edit);
        format!("[limits]\n{}", keys.join("\n"))
    };
    assert_eq!(resolve(&limits("force_max_n = 1000.0")), Ok(()));
    for (text, want) in [
        (
            limits("cw_height_max_m = 10.0"),
            "key `limits.cw_height_max_m`: expected a limit within the rig's `stroke_max_m` = 5.6 (the built-in reference rig), found 10",
        ),
        (
            limits("cw_height_min_m = 4.0"),
            "key `limits.cw_height_min_m`: expected a limit within the rig's `stroke_min_m` = 5",
        ),
        (
            limits("velocity_max_mps = 100.0"),
            "key `limits.velocity_max_mps`: expected a limit within the rig's `max_velocity_mps` = 1",
        ),
        (
            limits("acceleration_max_mps2 = 1e6"),
            "key `limits.acceleration_max_mps2`",
        ),
        (limits("force_max_n = 5e4"), "key `limits.force_max_n`"),
        (
            "safe_cw_height_m = 9.0".into(),
            "key `safe_cw_height_m`: expected a height within the command limits, 5 to 5.6 m, found 9",
        ),
        ("safe_cw_height_m = nan".into(), "key `safe_cw_height_m`"),
        (
            // The EN 50318 contact wire (22 kN, 1.35 kg/m) carries waves at 459.6 km/h.
            "[[speed_profile]]\ntime_s = 0.0\nspeed_kmh = 300.0\n[[speed_profile]]\ntime_s = 5.0\nspeed_kmh = 460.0".into(),
            "key `speed_profile[1].speed_kmh`: expected a speed below the contact-wire wave speed (459.6 km/h), found 460",
        ),
        (
            "safe_force_n = 5000.0".into(),
            "key `safe_force_n`: expected a force within the command limits, 0 to 1000 N, found 5000",
        ),
        ("safe_force_n = nan".into(), "key `safe_force_n`"),
        (
            "[compensation]\nactuator = { delay_s = nan, bandwidth_hz = 40.0, damping_ratio = 0.7 }".into(),
            "key `compensation.actuator.delay_s`: expected a finite number >= 0, found NaN",
        ),
        (
            "[compensation]\nactuator = { delay_s = 0.002, bandwidth_hz = 0.0, damping_ratio = 0.7 }".into(),
            "key `compensation.actuator.bandwidth_hz`",
        ),
        (
            "[compensation]\nactuator = { delay_s = 0.002, bandwidth_hz = 1e9, damping_ratio = 0.7 }".into(),
            "key `compensation.actuator.bandwidth_hz`: expected an actuator bandwidth between 0.1 and 1e5 Hz, found 1e9",
        ),
        (
            "[compensation]\nactuator = { delay_s = 1e6, bandwidth_hz = 40.0, damping_ratio = 0.7 }".into(),
            "key `compensation.actuator.delay_s`: expected a delay of at most 1 s, found 1000000",
        ),
        (
            "[compensation]\nextra_delay_s = -1.0".into(),
            "key `compensation.extra_delay_s`: expected a delay of 0 to 1 s, found -1",
        ),
        ("[compensation]\nextra_delay_s = nan".into(), "key `compensation.extra_delay_s`"),
        (
            "duration_s = 1e6".into(),
            "key `duration_s`: expected at most 20000000 cycles (10000 s at 2000 Hz), found 1000000 s",
        ),
        (
            "arm_cycles = 9000000000000000000".into(),
            "key `arm_cycles`: expected at most 120000 cycles (60 s at 2000 Hz), found 9000000000000000000",
        ),
        (
            // The built-in run (EN 50318, 320 km/h) starts at 55 m of the 1100 m line.
            "duration_s = 20.0".into(),
            "key `duration_s`: expected at most 11.74 s: running 20 s, the leading pantograph (starting at 55.0 m) would reach 1832.8 m of the 1100.0 m line",
        ),
        (
            // Faster than the run: the profile leaves the line within the run's 9 s.
            "[[speed_profile]]\ntime_s = 0.0\nspeed_kmh = 450.0".into(),
            "key `speed_profile`: expected at most 8.35 s: running 9 s",
        ),
        (
            "causality = \"displacement_in\"\n[compensation]\ninvert_lag = true".into(),
            "key `compensation.invert_lag`: expected false with causality = \"displacement_in\"",
        ),
        (
            "run = \"\"".into(),
            "key `run`: expected the path of a file, found an empty string",
        ),
        (
            "max_hz = 1e300".into(),
            "key `max_hz`: expected a cut-off above 0 and at most 1000 Hz",
        ),
        (
            "[supervisor]\nstale_after_cycles = 1000000000000".into(),
            "key `supervisor.stale_after_cycles`: expected at most one second of cycles, or 100 (2000 at 2000 Hz)",
        ),
        (
            "[supervisor]\nmax_input_age_cycles = 5000".into(),
            "key `supervisor.max_input_age_cycles`",
        ),
        (
            "[supervisor]\nanomaly_window_cycles = 1000000000".into(),
            "key `supervisor.anomaly_window_cycles`: expected at most a minute of cycles",
        ),
        (
            "[supervisor]\ncreated_power_window_s = 1e9".into(),
            "key `supervisor.created_power_window_s`: expected one period (0.0005 s) to 10 s",
        ),
    ] {
        let msg = resolve(&text).expect_err(&text).to_string();
        assert!(
            msg.starts_with("emulate.toml") && msg.contains(want),
            "{text}:\n{msg}\nwanted: {want}"
        );
    }
    // A rig whose stroke does not hold the line's contact wire (5.3 m) is refused before the
    // model is built.
    let dir = std::env::temp_dir().join(format!("catenary-configs-stroke-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let rig = dir.join("high-rig.toml");
    std::fs::write(
        &rig,
        "schema_version = 1\nstroke_min_m = 5.5\nstroke_max_m = 5.9\n",
    )
    .unwrap();
    let msg = resolve(&format!("rig = \"{}\"", rig.display()))
        .expect_err("stroke above the wire")
        .to_string();
    assert!(
        msg.contains("key `rig`: expected a rig whose stroke holds the line's contact-wire height 5.3 m: `stroke_min_m`…`stroke_max_m` = 5.5…5.9 m")
            && msg.contains("high-rig.toml"),
        "{msg}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
    // A rig file's delay has the same bound.
    let rig = catenary::rig::RigConfig::parse(
        Path::new("rig.toml"),
        "schema_version = 1\n[actuator]\ndelay_s = 1e6\nbandwidth_hz = 40.0\ndamping_ratio = 0.7",
    )
    .expect_err("a delay of 11 days");
    assert!(rig.to_string().contains("key `actuator.delay_s`"), "{rig}");
}

#[test]
fn a_mesh_too_fine_to_build_is_refused_before_it_is_built() {
    use catenary::fem::mesh::{MAX_STATIONS, Mesh};
    let line = en50318::line().expect("line");
    // The bound holds (the real mesh has no more stations) and is not loose.
    let stations = Mesh::new(&line).x_m.len() as f64;
    let bound = Mesh::station_bound(&line);
    assert!(
        bound >= stations && bound < 1.2 * stations,
        "{bound} for {stations}"
    );
    // 1 100 m in 10 µm elements: 1.1e8 stations, refused without allocating them.
    let fine = line.with_element_length(1e-5);
    assert!(Mesh::station_bound(&fine) > MAX_STATIONS as f64);
    let err = catenary::statics::prepare(&fine)
        .expect_err("too fine")
        .to_string();
    assert!(
        err.contains("mesh too large") && err.contains("mesh.target_element_length_m"),
        "{err}"
    );
}

#[test]
fn a_pantograph_that_does_not_push_up_is_refused() {
    let down = edit(en50318::PANTOGRAPH_TOML, &[("a_n = 70.0", "a_n = -100.0")]);
    let read = |path: &Path| -> Result<String, ConfigError> {
        if path
            .to_string_lossy()
            .ends_with("pantographs/en50318-2018.toml")
        {
            Ok(down.clone())
        } else {
            built_in_file(path)
        }
    };
    let err = RunSpec::parse_with(Path::new(FILE), shipped_text(Kind::Run), &read)
        .expect_err("pulls down")
        .to_string();
    // 0.00097·320² − 100 = −0.7 N.
    assert!(
        err.contains("key `pantographs[0].config`")
            && err.contains("expected a pantograph pushing up at 320 km/h")
            && err.contains("of -0.7 N"),
        "{err}"
    );
}

/// `docs/configs.md` lists every plausible range as the code has it: one row per constant of
/// `catenary::spec::plausible::ALL`, with its bounds and unit.
#[test]
fn the_documented_plausible_ranges_are_those_of_the_code() {
    use catenary::spec::plausible::{ALL, readable};
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/configs.md");
    let doc = fs::read_to_string(&path).expect("docs/configs.md");
    for (name, r) in ALL {
        let row = doc
            .lines()
            .find(|l| l.starts_with(&format!("| `{name}` |")))
            .unwrap_or_else(|| panic!("docs/configs.md has no row for {name}"));
        let unit = if r.unit.is_empty() { "–" } else { r.unit };
        let want = format!("| {} | {} | {unit} |", readable(r.min), readable(r.max));
        assert!(row.contains(&want), "{name}: `{want}` not in: {row}");
    }
}
