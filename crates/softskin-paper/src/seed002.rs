//! Seed 002 (the Wren rotary actuator) against the paper: Fig. 5's
//! features (Table I at 1 bar), the identifiable set and condition (15)'s
//! pressures on C1-C3 (section IV.B, Table III), condition (14)'s
//! admissible `dE` and worst-case corner (Fig. 6), and R1-R3's motion at
//! 0.92 bar with the paper's calibrated moduli (section V: the text gives
//! R2's numbers only).

use crate::comparison::{Comparison, Judge, Kind, Values};
use crate::tables::{load, Table};
use crate::PaperError;
use softskin_wren::accuracy::{
    condition14, condition15_on_ramp, dxi, Inaccuracies, Sampling, Workspace,
};
use softskin_wren::chamber::{theta0_from_degrees, Design, Materials};
use softskin_wren::design::CALIBRATED;
use softskin_wren::identify::{identifiability, Scaling, XI_NAMES};
use softskin_wren::measure::{paper_calibration, xi_jacobian};
use softskin_wren::shell::{simulate, ShellSettings};
use softskin_wren::WrenError;

fn wren(case: &str) -> impl Fn(WrenError) -> PaperError + '_ {
    move |source| PaperError::Wren {
        case: case.to_string(),
        source,
    }
}

/// The first `x` where `y` changes sign (linear interpolation); NaN if none.
pub fn zero_crossing(x: &[f64], y: &[f64]) -> f64 {
    for i in 0..x.len().min(y.len()).saturating_sub(1) {
        if y[i] == 0.0 {
            return x[i];
        }
        if y[i] * y[i + 1] < 0.0 {
            return x[i] - y[i] * (x[i + 1] - x[i]) / (y[i + 1] - y[i]);
        }
    }
    f64::NAN
}

struct Sources {
    results: Table,
}

impl Sources {
    fn src(&self, q: &str) -> Result<String, PaperError> {
        let section = self.results.cell(q, "section")?;
        Ok(self.results.source(&format!("row {q}, section {section}")))
    }

    fn value(&self, q: &str) -> Result<f64, PaperError> {
        self.results.quantity(q)
    }
}

/// Fig. 5 (section III.C): Table I at 1 bar over `theta0 = 40..85 deg`.
fn fig5(
    s: &Sources,
    settings: &ShellSettings,
    out: &mut Vec<Comparison>,
) -> Result<(), PaperError> {
    let case = "Table I, 1 bar";
    let thetas: Vec<f64> = (0..10).map(|k| 40.0 + 5.0 * k as f64).collect();
    let mut u = Vec::with_capacity(thetas.len());
    let mut phi = Vec::with_capacity(thetas.len());
    for &t in &thetas {
        let d = Design::table1(theta0_from_degrees("theta0", t).map_err(wren(case))?);
        let one_bar = ShellSettings {
            pressure: 1e5,
            ..*settings
        };
        let run = simulate(&d, &Materials::TABLE1, &one_bar).map_err(wren(case))?;
        u.push(run.final_u_z() * 1e3);
        phi.push(run.final_phi_z().to_degrees());
    }
    out.push(
        Judge::noted(
            "at 1 bar; the zero moves with the pressure under the printed reading (docs/wren.md): \
         the translation_at_55deg rows check the text's 'for any pressure'",
        )
        .row(Values {
            quantity: "zero_translation_theta0",
            case,
            paper: s.value("pure_rotation_theta0")?,
            model: zero_crossing(&thetas, &u),
            units: "deg",
            source: &s.src("pure_rotation_theta0")?,
        })?,
    );
    // the text: "for theta0 about 55 degrees translation is close to zero
    // for any pressure" (Fig. 5: 0.2 to 1 bar)
    for k in 1..=5 {
        let pressure = 0.2e5 * f64::from(k);
        let case = format!("Table I, theta0 55 deg, {:.1} bar", pressure / 1e5);
        let d = Design::table1(55f64.to_radians());
        let at = ShellSettings {
            pressure,
            ..*settings
        };
        let run = simulate(&d, &Materials::TABLE1, &at).map_err(wren(&case))?;
        out.push(
            Judge::noted("the paper's 'close to zero' as 0 mm, within the tolerance").row(
                Values {
                    quantity: "translation_at_55deg",
                    case: &case,
                    paper: 0.0,
                    model: run.final_u_z() * 1e3,
                    units: "mm",
                    source: &s.src("pure_rotation_theta0")?,
                },
            )?,
        );
    }
    let case = "Table I, 1 bar, theta0 40-85 deg";
    out.push(
        Judge {
            kind: Kind::AxisExtent,
            ..Judge::noted("Fig. 5's axis spans -4 to 4 mm: a range, not a result")
        }
        .row(Values {
            quantity: "fig5_most_negative_translation",
            case,
            paper: -s.value("fig5_translation_axis")?,
            model: u.iter().copied().fold(f64::INFINITY, f64::min),
            units: "mm",
            source: &s.src("fig5_translation_axis")?,
        })?,
    );
    out.push(
        Judge {
            kind: Kind::AxisExtent,
            ..Judge::noted("Fig. 5's axis spans -40 to 40 deg: a range, not a result")
        }
        .row(Values {
            quantity: "fig5_largest_rotation",
            case,
            paper: s.value("fig5_rotation_axis")?,
            model: phi.iter().map(|p| p.abs()).fold(0.0, f64::max),
            units: "deg",
            source: &s.src("fig5_rotation_axis")?,
        })?,
    );
    Ok(())
}

/// Section IV.B: the identifiable set on C1-C3 and condition (15).
fn identification(
    s: &Sources,
    settings: &ShellSettings,
    out: &mut Vec<Comparison>,
) -> Result<(), PaperError> {
    let case = "C1-C3";
    let m = Materials::TABLE1;
    let cal = paper_calibration();
    let jacs = cal
        .iter()
        .map(|a| xi_jacobian(a, &m, settings))
        .collect::<Result<Vec<_>, _>>()
        .map_err(wren(case))?;
    let ident = identifiability(&jacs, &Scaling::paper(), 1.0).map_err(wren(case))?;
    let names: Vec<&str> = XI_NAMES
        .iter()
        .zip(ident.identifiable)
        .filter(|(_, ok)| *ok)
        .map(|(n, _)| *n)
        .collect();
    out.push(Judge::default().row(Values {
        quantity: "identifiable_parameters",
        case: &format!("C1-C3: {}", names.join(", ")),
        paper: s.value("identifiable_parameters")?,
        model: names.len() as f64,
        units: "-",
        source: &s.src("identifiable_parameters")?,
    })?);
    let t3 = load("seed002_table3_poses")?;
    let src3 = t3.source("Table III, section IV.B");
    let printed = t3.numbers("condition_min_pressure")?;
    for (a, (name, pmin)) in cal
        .iter()
        .zip(t3.strings("actuator")?.into_iter().zip(printed))
    {
        let p = condition15_on_ramp(a, &m, &dxi(75e6, 0.1), &Inaccuracies::default(), settings)
            .map_err(wren(name))?
            .min_pressure;
        let judge = match p {
            Some(_) => Judge::default(),
            None => Judge::noted("condition (15) never holds from 0 to 1 bar in the model"),
        };
        out.push(judge.row(Values {
            quantity: "condition15_min_pressure",
            case: name,
            paper: pmin,
            model: p.map_or(f64::NAN, |p| p / 1e5),
            units: "bar",
            source: &src3,
        })?);
    }
    Ok(())
}

/// Condition (14) over Table II (Fig. 6) and the worst-case corner.
fn accuracy(
    s: &Sources,
    settings: &ShellSettings,
    out: &mut Vec<Comparison>,
) -> Result<(), PaperError> {
    let case = "Table II";
    let mut ws = Workspace::table2();
    ws.theta0.min = theta0_from_degrees("theta0_min_deg", 40.0).map_err(wren(case))?;
    ws.theta0.max = theta0_from_degrees("theta0_max_deg", 85.0).map_err(wren(case))?;
    let sampling = Sampling::default();
    let acc = condition14(
        &ws,
        &sampling,
        &Materials::TABLE1,
        &Inaccuracies::default(),
        settings,
    )
    .map_err(wren(case))?;
    let th: Vec<f64> = acc.theta0.iter().map(|t| t.to_degrees()).collect();
    // the dnu sample nearest the paper's 0.1
    let k = (0..acc.dnu.len())
        .min_by(|&a, &b| {
            (acc.dnu[a] - 0.1)
                .abs()
                .total_cmp(&(acc.dnu[b] - 0.1).abs())
        })
        .ok_or_else(|| PaperError::Setting {
            field: "dnu",
            reason: "no dnu sample".to_string(),
        })?;
    for (row, de) in [("u_z", &acc.de_max[0]), ("phi_z", &acc.de_max[1])] {
        let col: Vec<f64> = de.iter().map(|r| r[k]).collect();
        out.push(
            Judge {
                kind: Kind::ReadFromFigure,
                ..Judge::default()
            }
            .row(Values {
                quantity: "fig6_zero_de_theta0",
                case: &format!("{row} row, dnu = 0.1"),
                paper: s.value("fig6_zero_de_theta0")?,
                model: zero_crossing(&th, &col),
                units: "deg",
                source: &s.src("fig6_zero_de_theta0")?,
            })?,
        );
    }
    out.push(
        Judge {
            at_least: true,
            ..Judge::noted(
                "a bound: the paper sets dE = 75 MPa below the admissible value, so the \
                 model's admissible dE must be at least 75 MPa (negative: none is admissible)",
            )
        }
        .row(Values {
            quantity: "accuracy_modulus",
            case: "theta0 70-85 deg, dnu = 0.1",
            paper: s.value("accuracy_modulus")?,
            model: acc.admissible_de_over(70f64.to_radians(), 85f64.to_radians()) / 1e6,
            units: "MPa",
            source: &s.src("accuracy_modulus")?,
        })?,
    );
    // the reduced workspace's worst sample: the theta0 >= 70 deg with the
    // smallest joint admissible dE at dnu = 0.1
    let worst = (0..th.len())
        .filter(|&i| th[i] >= 70.0 - 1e-9)
        .min_by(|&a, &b| acc.de_max_joint[a][k].total_cmp(&acc.de_max_joint[b][k]))
        .and_then(|i| acc.worst_per_theta0.get(i).map(|w| (i, w)));
    let Some((i, w)) = worst else {
        return Err(PaperError::Setting {
            field: "theta0",
            reason: "no sample with theta0 >= 70 deg".to_string(),
        });
    };
    let case = format!("theta0 {:.0} deg", th[i]);
    let d = &w.design;
    for (q, v, units) in [
        ("worst_corner_pressure", w.pressure / 1e5, "bar"),
        ("worst_corner_t0", d.t0 * 1e3, "mm"),
        ("worst_corner_t_vw", d.t_vw * 1e3, "mm"),
        ("worst_corner_w_vw", d.w_vw * 1e3, "mm"),
        ("worst_corner_n", f64::from(d.n), "-"),
    ] {
        out.push(Judge::default().row(Values {
            quantity: q,
            case: &case,
            paper: s.value(q)?,
            model: v,
            units,
            source: &s.src(q)?,
        })?);
    }
    Ok(())
}

/// Section V: R1-R3 at 0.92 bar with the calibrated moduli.
fn rotary(
    s: &Sources,
    settings: &ShellSettings,
    out: &mut Vec<Comparison>,
) -> Result<(), PaperError> {
    let t5 = load("seed002_table5_rotary_actuators")?;
    let p = s.value("R2_pressure")? * 1e5;
    let col = |c: &str| t5.numbers(c);
    let (t0, theta0, t_vw, w_vw, n) = (
        col("t0")?,
        col("theta0")?,
        col("t_vw")?,
        col("w_vw")?,
        col("n")?,
    );
    for (i, name) in t5.strings("actuator")?.into_iter().enumerate() {
        let design = Design {
            t0: t0[i] * 1e-3,
            t_vw: t_vw[i] * 1e-3,
            w_vw: w_vw[i] * 1e-3,
            n: n[i] as u32,
            ..Design::table1(theta0_from_degrees("theta0", theta0[i]).map_err(wren(name))?)
        };
        let run = simulate(
            &design,
            &CALIBRATED,
            &ShellSettings {
                pressure: p,
                ..*settings
            },
        )
        .map_err(wren(name))?;
        let rot = run.final_phi_z().to_degrees();
        let trans = run.final_u_z() * 1e3;
        if name == "R2" {
            out.push(
                Judge {
                    magnitude: true,
                    ..Judge::noted(
                        "the paper gives a magnitude ('up to 13 degrees'); the model's rotation \
                         is signed and judged by its size",
                    )
                }
                .row(Values {
                    quantity: "rotation_0.92bar",
                    case: name,
                    paper: s.value("R2_rotation")?,
                    model: rot,
                    units: "deg",
                    source: &s.src("R2_rotation")?,
                })?,
            );
            out.push(
                Judge {
                    magnitude: true,
                    ..Judge::noted(
                        "the paper gives a magnitude ('for 0.33 mm'); the model's translation is \
                         signed (negative: the cap moves toward the base) and judged by its size",
                    )
                }
                .row(Values {
                    quantity: "translation_0.92bar",
                    case: name,
                    paper: s.value("R2_translation")?,
                    model: trans,
                    units: "mm",
                    source: &s.src("R2_translation")?,
                })?,
            );
        } else {
            let why = Judge {
                kind: Kind::NotReported,
                ..Judge::noted(
                    "the paper reports R2 only (section V: R1 and R3 do not reach steady state \
                     above 0.6 bar)",
                )
            };
            out.push(why.row(Values {
                quantity: "rotation_0.92bar",
                case: name,
                paper: f64::NAN,
                model: rot,
                units: "deg",
                source: &s.src("R2_rotation")?,
            })?);
            out.push(why.row(Values {
                quantity: "translation_0.92bar",
                case: name,
                paper: f64::NAN,
                model: trans,
                units: "mm",
                source: &s.src("R2_translation")?,
            })?);
        }
    }
    Ok(())
}

/// Seed 002's rows under the shell model's `settings` (its reading of
/// eqs. 9-10; the pressure of each run is set by the row).
pub fn rows(settings: &ShellSettings) -> Result<Vec<Comparison>, PaperError> {
    let s = Sources {
        results: load("seed002_results")?,
    };
    let mut out = Vec::new();
    fig5(&s, settings, &mut out)?;
    identification(&s, settings, &mut out)?;
    accuracy(&s, settings, &mut out)?;
    rotary(&s, settings, &mut out)?;
    Ok(out)
}
