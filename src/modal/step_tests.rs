//! Unit tests of the step's caches and screens: each must change nothing but the cost.

use super::ModalStepper;
use crate::modal::short_case::short_double_case;

/// The dropper–dropper table is a cache: with no table at all (every pair computed when
/// needed) the run is the same bit for bit, on a case with several droppers slack at once.
#[test]
fn the_dropper_pair_table_changes_nothing_but_the_cost() {
    let case = short_double_case();
    let (model, settings, starts) = (&case.model, case.settings, &case.starts);
    let mut tabled = ModalStepper::new(model, starts, &[], settings).unwrap();
    let mut untabled = ModalStepper::new(model, starts, &[], settings).unwrap();
    untabled.build_pair_table(-1.0);
    assert!(untabled.pair_val.is_empty());
    assert!(tabled.pair_val.len() > model.droppers.len());
    let max_slack = run_side_by_side(&mut tabled, &mut untabled, 2500);
    assert!(
        max_slack >= 2,
        "several droppers slack at once ({max_slack})"
    );
}

/// The screens of the dropper checks change nothing but the cost: a run with every check
/// exact is the same bit for bit, with the droppers sharing one damping ratio (the fused
/// z = q + (c/k)·q̇ check: drift and single-precision screens) and with per-dropper ratios
/// (q and q̇ screened separately in single precision).
#[test]
fn the_dropper_check_screens_change_nothing_but_the_cost() {
    let case = short_double_case();
    let mixed = mixed_damping(&case.model);
    for (model, fused) in [(&case.model, true), (&mixed, false)] {
        let (settings, starts) = (case.settings, &case.starts);
        let mut screened = ModalStepper::new(model, starts, &[], settings).unwrap();
        let mut exact = ModalStepper::new(model, starts, &[], settings).unwrap();
        assert_eq!(screened.dropper_ratio_s.is_some(), fused);
        exact.checks.enabled = false;
        let max_slack = run_side_by_side(&mut screened, &mut exact, 2500);
        let (s, e) = (screened.counters(), exact.counters());
        assert!(
            max_slack >= 2,
            "several droppers slack at once ({max_slack})"
        );
        assert_eq!(e.drift_checks + e.single_checks, 0);
        let all = s.drift_checks + s.single_checks + s.exact_checks;
        assert_eq!(all, e.exact_checks);
        // The screens decide nearly every check; some land inside their bounds.
        assert!(s.exact_checks * 20 < all, "fused {fused}: {s:?}");
        if fused {
            // A third on this short line (58 % on the full EN 50318 line).
            assert!(s.drift_checks * 5 > all, "{s:?}");
        } else {
            assert_eq!(s.drift_checks, 0);
        }
    }
}

/// Steps two steppers of one model side by side, asserting that their contact forces agree
/// bit for bit and their droppers' slack states at every step; returns the most droppers
/// slack at once.
fn run_side_by_side(a: &mut ModalStepper, b: &mut ModalStepper, steps: usize) -> usize {
    let mut max_slack = 0;
    for step in 0..steps {
        a.step().unwrap();
        b.step().unwrap();
        max_slack = max_slack.max(a.slack_count());
        for i in 0..a.pantograph_count() {
            assert_eq!(
                a.contact_force_n(i).to_bits(),
                b.contact_force_n(i).to_bits(),
                "step {step}, pantograph {i}"
            );
        }
        for d in 0..a.model().droppers.len() {
            assert_eq!(
                a.dropper_slack(d),
                b.dropper_slack(d),
                "step {step}, dropper {d}"
            );
        }
    }
    max_slack
}

/// The step's first pass (`prepare`) gives, bit for bit, what separate passes over the modes
/// give: the free response, r_p·q̃ and r_p·(b₁q∘r_p') of the contact rows, and for the
/// droppers slack at the start of a step their free-response force; their entries with the
/// contact rows (from the stations' products) equal the separate pass's within a rounding
/// bound, and the cached products those computed again bit for bit; with the droppers sharing
/// one damping ratio and without.
#[test]
fn the_first_pass_and_the_entries_equal_the_separate_passes() {
    use crate::modal::kernels::{dot, dot_scaled2};
    let case = short_double_case();
    let mixed = mixed_damping(&case.model);
    let m = case.model.mode_count();
    // Several blocks of the pass, and a tail after the last chunk of eight.
    assert!(
        m > 2 * super::prepare::PREPARE_BLOCK && m % 8 != 0,
        "{m} modes"
    );
    let bits = |x: f64| x.to_bits();
    for (model, fused) in [(&case.model, true), (&mixed, false)] {
        let mut s = ModalStepper::new(model, &case.starts, &[], case.settings).unwrap();
        let (np, nd) = (s.pantograph_count(), model.droppers.len());
        let mut checked_droppers = 0;
        let mut pair_steps = 0;
        for step in 0..2500 {
            let (q, v, p0) = (s.q.clone(), s.v.clone(), s.p_prev.clone());
            let slack_before = s.slack_list.clone();
            s.step().unwrap();
            for k in 0..m {
                let qn = s.a11[k] * q[k] + s.a12[k] * v[k] + s.b0q[k] * p0[k];
                let vn = s.a21[k] * q[k] + s.a22[k] * v[k] + s.b0v[k] * p0[k];
                assert_eq!(bits(s.q_pred[k]), bits(qn), "step {step}, mode {k}");
                assert_eq!(bits(s.v_pred[k]), bits(vn), "step {step}, mode {k}");
                if let Some(ratio) = s.dropper_ratio_s {
                    assert_eq!(bits(s.z_pred[k]), bits(qn + ratio * vn));
                }
            }
            let res = &model.residual;
            for p in 0..np {
                let row = &s.slots[p].row;
                let mut expect = vec![0.0; m];
                model.contact_row_into(s.pantograph_x_m(p), &mut expect);
                assert!(row.iter().zip(&expect).all(|(a, b)| bits(*a) == bits(*b)));
                assert_eq!(bits(s.c_free[p]), bits(dot(row, &s.q_pred)));
                for p2 in 0..np {
                    let rr = res.between(&s.slots[p].vec, &s.slots[p2].vec);
                    let c = dot_scaled2(row, &s.b1q, &s.b1q, &s.slots[p2].row).0 + rr;
                    assert_eq!(bits(s.cc[p * np + p2]), bits(c), "step {step}");
                }
            }
            let b1d = if s.b1z.is_empty() { &s.b1v } else { &s.b1z };
            for &d in &slack_before {
                let e = model.droppers[d];
                let r = model.dropper_row(d);
                let free = match s.dropper_ratio_s {
                    Some(_) => e.stiffness_n_per_m * dot(r, &s.z_pred),
                    None => {
                        e.stiffness_n_per_m * dot(r, &s.q_pred)
                            + e.damping_n_s_per_m * dot(r, &s.v_pred)
                    }
                };
                assert_eq!(bits(s.d_free[d]), bits(free), "step {step}, dropper {d}");
                for p in 0..np {
                    // The entries come from the stations' products (`step_entries.rs`), the
                    // sum associated per DOF row: equal to the separate pass up to rounding,
                    // within γ over the m + 8 roundings of Σ|r|·|b₁|·Σₖ|wₖ φₖ|.
                    let (rq, ry) = dot_scaled2(r, &s.b1q, b1d, &s.slots[p].row);
                    let rr = res.between(&s.slots[p].vec, &s.dropper_vecs[d]);
                    let dc = match s.dropper_ratio_s {
                        Some(_) => e.stiffness_n_per_m * (ry + rr),
                        None => e.stiffness_n_per_m * (rq + rr) + e.damping_n_s_per_m * ry,
                    };
                    let (el, w) = s.slots[p].weights;
                    let abs_row: Vec<f64> = (0..m)
                        .map(|k| {
                            w[0].abs() * model.cw_w_row(el)[k].abs()
                                + w[1].abs() * model.cw_rot_row(el)[k].abs()
                                + w[2].abs() * model.cw_w_row(el + 1)[k].abs()
                                + w[3].abs() * model.cw_rot_row(el + 1)[k].abs()
                        })
                        .collect();
                    let scale = |b: &[f64]| -> f64 {
                        (0..m).map(|k| r[k].abs() * b[k].abs() * abs_row[k]).sum()
                    };
                    let gam = 2.0 * (m as f64 + 16.0) * f64::EPSILON;
                    let tol_q = gam * scale(&s.b1q) + 1e-9 * rr.abs() + 1e-300;
                    let tol_y = gam * scale(b1d) + 1e-9 * rr.abs() + 1e-300;
                    let tol_dc = match s.dropper_ratio_s {
                        Some(_) => e.stiffness_n_per_m * tol_y,
                        None => e.stiffness_n_per_m * tol_q + e.damping_n_s_per_m * tol_y,
                    };
                    let got = s.cd[p * nd + d];
                    assert!(
                        (got - (rq + rr)).abs() <= tol_q,
                        "step {step}, dropper {d}: {got} against {}",
                        rq + rr
                    );
                    let got = s.dc[p * nd + d];
                    assert!(
                        (got - dc).abs() <= tol_dc,
                        "step {step}, dropper {d}: {got} against {dc}"
                    );
                    // The cache's values are those computed again, bit for bit.
                    let (a, b) = (s.station_products(d, el), s.station_products(d, el + 1));
                    let again = w[0] * a[0] + w[1] * a[1] + w[2] * b[0] + w[3] * b[1];
                    assert_eq!(
                        bits(s.cd[p * nd + d]),
                        bits(again + { w[0] * a[4] + w[1] * a[5] + w[2] * b[4] + w[3] * b[5] })
                    );
                }
            }
            checked_droppers = checked_droppers.max(slack_before.len());
            pair_steps += np * s.slack_list.len();
        }
        assert!(checked_droppers >= 2, "fused {fused}: {checked_droppers}");
        // A station's products serve the steps the head spends on its two elements.
        let computed = s.counters().entry_stations;
        assert!(
            computed > 0 && 3 * computed < pair_steps,
            "{computed} stations for {pair_steps} dropper-pantograph steps"
        );
    }
}

/// The model with per-dropper damping ratios (no shared c/k: the checks are not fused).
fn mixed_damping(model: &crate::modal::ReducedModel) -> crate::modal::ReducedModel {
    let mut mixed = model.clone();
    for (i, d) in mixed.droppers.iter_mut().enumerate() {
        d.damping_n_s_per_m *= 1.0 + 0.5 * (i % 3) as f64;
    }
    mixed
}

/// The window claim's check finds the droppers a too narrow window leaves taut though they
/// would be slack, and none with the run's windows.
#[test]
fn the_window_check_finds_slack_droppers_outside_a_too_narrow_window() {
    let case = short_double_case();
    let (model, starts) = (&case.model, &case.starts);
    let mut narrow = case.settings;
    (narrow.window_behind_m, narrow.window_ahead_m) = (0.5, 0.5);
    let mut found = [0usize; 2];
    for (i, settings) in [case.settings, narrow].into_iter().enumerate() {
        let mut s = ModalStepper::new(model, starts, &[], settings).unwrap();
        for _ in 0..2500 {
            s.step().unwrap();
            found[i] = found[i].max(s.slack_outside_window());
        }
    }
    assert_eq!(found[0], 0, "the run's windows hold");
    assert!(found[1] > 0, "a 1 m window misses slack droppers");
}

/// The emulator's readout at a contact point is the separate readings' values, bit for bit.
#[test]
fn the_contact_readout_equals_the_separate_readings() {
    let case = short_double_case();
    let mut s = ModalStepper::new(&case.model, &case.starts, &[], case.settings).unwrap();
    for step in 0..600 {
        s.step().unwrap();
        for i in 0..s.pantograph_count() {
            let r = s.contact_readout(i);
            let x = s.pantograph_x_m(i);
            let bits = |v: f64| v.to_bits();
            assert_eq!(
                bits(r.height_m),
                bits(s.cw_height_at_pantograph_m(i)),
                "step {step}"
            );
            assert_eq!(
                bits(r.modal_height_m),
                bits(s.cw_modal_height_at_pantograph_m(i)),
                "step {step}"
            );
            assert_eq!(
                bits(r.velocity_mps),
                bits(s.cw_velocity_mps(x)),
                "step {step}"
            );
            assert_eq!(
                bits(r.static_height_m),
                bits(case.model.static_cw_height_m(x))
            );
        }
    }
}
