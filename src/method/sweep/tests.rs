use super::*;

fn range(text: &str) -> Result<SpacingRange, SweepError> {
    text.parse()
}

fn reason(e: SweepError) -> String {
    match e {
        SweepError::BadRange { reason, .. } | SweepError::BadShard { reason, .. } => reason,
        other => panic!("not a parse error: {other:?}"),
    }
}

#[test]
fn spacing_range_expands_inclusive_of_the_end() {
    let r = range("95:320:5").expect("range");
    let v = r.values_m();
    assert_eq!(v.len(), 46);
    assert_eq!((v[0], v[1], v[45]), (95.0, 100.0, 320.0));
    // End off the grid: stops below it.
    assert_eq!(
        range("130:250:50").expect("r").values_m(),
        [130.0, 180.0, 230.0]
    );
    // One value.
    assert_eq!(range("200:200:10").expect("r").values_m(), [200.0]);
    // Decimal steps reach the end despite round-off (0.3/0.1 = 2.9999999999999996).
    assert_eq!(range("0:0.3:0.1").expect("r").values_m().len(), 4);
    // Blanks around the fields are accepted.
    assert_eq!(
        range(" 10 : 20 : 5 ").expect("r").values_m(),
        [10.0, 15.0, 20.0]
    );
}

#[test]
fn bad_spacing_ranges_say_what_is_wrong() {
    for (text, expected) in [
        ("95:320", "2 field(s) separated by `:`, expected 3"),
        ("95:320:5:1", "4 field(s) separated by `:`, expected 3"),
        ("", "1 field(s) separated by `:`, expected 3"),
        ("a:320:5", "START `a` is not a finite number"),
        ("95::5", "END `` is not a finite number"),
        ("95:320:inf", "STEP `inf` is not a finite number"),
        ("95:320:NaN", "STEP `NaN` is not a finite number"),
        ("-5:320:5", "START must not be negative"),
        ("320:95:5", "END must not be below START"),
        ("95:320:0", "STEP must be positive"),
        ("95:320:-5", "STEP must be positive"),
        ("0:1e9:1", "more than 100000 spacings; use a larger STEP"),
    ] {
        assert_eq!(reason(range(text).expect_err(text)), expected, "{text}");
    }
    let message = range("95:320").expect_err("bad").to_string();
    assert!(
        message.contains("`95:320`") && message.contains("START:END:STEP"),
        "{message}"
    );
}

#[test]
fn shards_parse_and_partition_the_cases() {
    let shards: Vec<Shard> = (1..=3)
        .map(|i| format!("{i}/3").parse().expect("shard"))
        .collect();
    assert_eq!(shards[1], Shard { index: 2, count: 3 });
    assert_eq!(shards[1].to_string(), "2/3");
    let mut all: Vec<usize> = shards.iter().flat_map(|s| s.select(11)).collect();
    all.sort_unstable();
    assert_eq!(all, (0..11).collect::<Vec<_>>(), "disjoint and complete");
    assert_eq!(shards[0].select(11), [0, 3, 6, 9]);
    assert_eq!("1/1".parse::<Shard>().expect("s").select(3), [0, 1, 2]);
    // More shards than cases: some shards are empty, which is fine.
    assert!("5/8".parse::<Shard>().expect("s").select(3).is_empty());
}

#[test]
fn bad_shards_say_what_is_wrong() {
    for (text, expected) in [
        ("3", "no `/` between i and n"),
        ("a/3", "i is not a whole number"),
        ("1/b", "n is not a whole number"),
        ("-1/3", "i is not a whole number"),
        ("1.5/3", "i is not a whole number"),
        ("1/0", "n must be at least 1"),
        ("0/3", "i must be between 1 and n"),
        ("4/3", "i must be between 1 and n"),
    ] {
        assert_eq!(
            reason(text.parse::<Shard>().expect_err(text)),
            expected,
            "{text}"
        );
    }
    let message = "4/3".parse::<Shard>().expect_err("bad").to_string();
    assert!(
        message.contains("`4/3`") && message.contains("1 <= i <= n"),
        "{message}"
    );
}

fn plan() -> SweepPlan {
    SweepPlan {
        run_name: "test".into(),
        speeds_mps: vec![80.0, 90.0],
        spacings_m: vec![100.0, 150.0, 200.0],
        model: SweepModel::Full,
        time_step_s: Some(5e-4),
    }
}

/// Rows with distinct numbers per case and pantograph (no simulation).
fn rows_of(plan: &SweepPlan, cases: &[usize]) -> Vec<SweepRow> {
    let all = plan.cases();
    cases
        .iter()
        .flat_map(|&c| {
            let case = all[c];
            (0..2).map(move |p| SweepRow {
                case: c,
                speed_mps: case.speed_mps,
                spacing_m: case.spacing_m,
                pantograph: p,
                behind_leading_m: if p == 0 { 0.0 } else { case.spacing_m },
                mean_n: 100.0 + c as f64 / 3.0,
                std_n: 20.0 + p as f64 / 7.0,
                std_0_5hz_n: 1.0,
                std_5_20hz_n: 2.0,
                stat_max_n: 3.0,
                stat_min_n: 4.0,
                max_n: 5.0,
                min_n: 6.0,
                contact_loss_percent: 0.0,
                max_support_uplift_m: 0.05,
            })
        })
        .collect()
}

fn shard_result(plan: &SweepPlan, index: usize, count: usize) -> SweepResult {
    let shard = Shard { index, count };
    SweepResult::new(
        plan.clone(),
        Some(shard),
        vec![],
        rows_of(plan, &shard.select(plan.case_count())),
    )
}

#[test]
fn plan_lists_speed_major_cases() {
    let cases = plan().cases();
    assert_eq!(cases.len(), 6);
    assert_eq!(
        (cases[4].index, cases[4].speed_mps, cases[4].spacing_m),
        (4, 90.0, 150.0)
    );
}

#[test]
fn merged_shards_equal_the_whole_sweep_in_any_order() {
    let plan = plan();
    let whole = SweepResult::new(
        plan.clone(),
        None,
        vec![],
        rows_of(&plan, &[0, 1, 2, 3, 4, 5]),
    );
    let parts = [
        shard_result(&plan, 3, 4),
        shard_result(&plan, 1, 4),
        shard_result(&plan, 4, 4),
        shard_result(&plan, 2, 4),
    ];
    assert_eq!(merge(&parts).expect("merge"), whole);
}

#[test]
fn merge_rejects_incomplete_or_foreign_shards() {
    let plan = plan();
    let (a, b) = (shard_result(&plan, 1, 2), shard_result(&plan, 2, 2));
    assert_eq!(merge(&[]), Err(SweepError::NoShards));
    assert_eq!(
        merge(std::slice::from_ref(&a)),
        Err(SweepError::MissingShards {
            missing: vec![2],
            count: 2
        })
    );
    assert_eq!(
        merge(&[a.clone(), a.clone()]),
        Err(SweepError::DuplicateShard { index: 1, count: 2 })
    );
    let mut other = b.clone();
    other.plan.spacings_m[0] = 101.0;
    assert!(matches!(
        merge(&[a.clone(), other]),
        Err(SweepError::Mismatch {
            part: 2,
            what: "the plan"
        })
    ));
    assert!(matches!(
        merge(&[a.clone(), shard_result(&plan, 2, 3)]),
        Err(SweepError::Mismatch {
            what: "the shard count",
            ..
        })
    ));
    let whole = SweepResult::new(plan.clone(), None, vec![], vec![]);
    assert_eq!(merge(&[whole]), Err(SweepError::NotAShard { part: 1 }));
    let mut short = b.clone();
    short.rows.retain(|r| r.case != 3);
    assert!(matches!(
        merge(&[a.clone(), short]),
        Err(SweepError::BadShardContent { index: 2, .. })
    ));
    let mut foreign = b.clone();
    foreign.rows.extend(rows_of(&plan, &[0]));
    assert!(matches!(
        merge(&[a.clone(), foreign]),
        Err(SweepError::BadShardContent { index: 2, .. })
    ));
    // A row moved to another spacing than its case's, a pantograph's row missing or doubled,
    // and a shard of one pantograph merged with a shard of two.
    let mut moved = b.clone();
    moved.rows[0].spacing_m += 1.0;
    let e = merge(&[a.clone(), moved]).unwrap_err().to_string();
    assert!(e.contains("the plan's case at"), "{e}");
    let mut lost = b.clone();
    lost.rows.retain(|r| !(r.case == 3 && r.pantograph == 1));
    let e = merge(&[a.clone(), lost]).unwrap_err().to_string();
    assert!(
        e.contains("case 3 holds the rows of pantographs [0]"),
        "{e}"
    );
    let mut doubled = b.clone();
    let extra = doubled.rows[1].clone();
    doubled.rows.push(extra);
    let e = merge(&[a.clone(), doubled]).unwrap_err();
    assert!(
        matches!(e, SweepError::BadShardContent { index: 2, .. }),
        "{e}"
    );
    // The repeated row shows as a repeat of one of the two pantographs, not as a third one.
    assert!(e.to_string().contains("expected one each of 0 to 1"), "{e}");
    // A tampered index far out of range is a bad shard, not an overflow or a huge table.
    let mut tampered = b.clone();
    tampered.rows[1].pantograph = usize::MAX;
    let e = merge(&[a.clone(), tampered]).unwrap_err();
    assert!(
        matches!(e, SweepError::BadShardContent { index: 2, .. }),
        "{e}"
    );
    let mut single = b.clone();
    single.rows.retain(|r| r.pantograph == 0);
    assert!(matches!(
        merge(&[a.clone(), single]),
        Err(SweepError::PantographCount {
            part: 2,
            found: 1,
            expected: 2
        })
    ));
    let mut old = b;
    old.format_version = 0;
    assert!(matches!(
        merge(&[a, old]),
        Err(SweepError::FormatVersion { part: 2, .. })
    ));
}

#[test]
fn shard_files_round_trip_through_json_bit_for_bit() {
    let mut part = shard_result(&plan(), 1, 2);
    part.rows[0].std_n = 0.1 + 0.2; // 0.30000000000000004: needs exact float parsing
    part.rows[1].mean_n = 1.0 / 3.0;
    let text = serde_json::to_string(&part).expect("json");
    let back: SweepResult = serde_json::from_str(&text).expect("parse");
    assert_eq!(back, part);
    for (x, y) in back.rows.iter().zip(&part.rows) {
        assert_eq!(x.std_n.to_bits(), y.std_n.to_bits());
        assert_eq!(x.mean_n.to_bits(), y.mean_n.to_bits());
    }
}
