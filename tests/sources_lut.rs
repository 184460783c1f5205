//! chimes LUT: build from a source, interpolation exactness, leave-one-out error estimate against the
//! true error of an analytic source, save/load, and errors.
mod sources_common;
use chimes::atmosphere::AtmosphereSpectrum;
use chimes::lut::{self, Axis, Lut, LutProvenance, LutSource, format, interp};
use chimes::sources::{AtmosphereSource, Provenance, Terms};
use sources_common as common;

/// An analytic source: the synthetic atmosphere with aerosol optical depth scaled by `aerosol.aot550`
/// and water absorption by `atmosphere.water_vapour_g_cm2` (smooth, nonlinear).
struct Analytic;

impl AtmosphereSource for Analytic {
    fn name(&self) -> &str {
        "analytic"
    }
    fn spectrum(&self, params: &[(String, f64)]) -> chimes::Result<AtmosphereSpectrum> {
        let get = |k: &str| params.iter().find(|(n, _)| n == k).map_or(1.0, |p| p.1);
        let (aot, w) = (get("aerosol.aot550"), get("atmosphere.water_vapour_g_cm2"));
        let wl = common::grid(400.0, 1000.0, 100.0);
        let mut t: Terms = common::synthetic_terms(&wl);
        for i in 0..wl.len() {
            t.t_dir_down[i] = t.t_dir_down[i].powf(aot);
            t.path_radiance_w_m2_sr_um[i] *= (0.5 + aot).powi(2);
            if let Some(g) = t.t_gas_down.as_mut() {
                g[i] = g[i].powf(w);
            }
        }
        t.into_spectrum(&mut Provenance::default())
    }
}

fn axes(n_aot: usize) -> Vec<Axis> {
    vec![
        Axis {
            name: "aerosol.aot550".into(),
            unit: "1".into(),
            values: (0..n_aot)
                .map(|i| 0.1 + 0.8 * i as f64 / (n_aot - 1) as f64)
                .collect(),
        },
        Axis {
            name: "atmosphere.water_vapour_g_cm2".into(),
            unit: lut::unit_of("atmosphere.water_vapour_g_cm2"),
            values: vec![0.5, 1.5, 2.5, 3.5],
        },
    ]
}

fn p(aot: f64, w: f64) -> Vec<(String, f64)> {
    vec![
        ("aerosol.aot550".into(), aot),
        ("atmosphere.water_vapour_g_cm2".into(), w),
    ]
}

#[test]
fn exact_at_nodes_and_between_for_linear_dependence() {
    let l = Lut::build(axes(5), &Analytic, LutProvenance::default()).unwrap();
    let s = LutSource {
        name: "t".into(),
        lut: l,
    };
    let at = p(0.3, 2.5);
    let (a, b) = (s.spectrum(&at).unwrap(), Analytic.spectrum(&at).unwrap());
    for ((_, x), (_, y)) in a.columns().iter().zip(b.columns()) {
        for (u, v) in x.iter().zip(y) {
            assert!((u - v).abs() <= 1e-12 * v.abs().max(1.0), "{u} {v}");
        }
    }
    // e_toa does not depend on the parameters: interpolation must return it unchanged.
    let mid = s.spectrum(&p(0.37, 1.1)).unwrap();
    let direct = Analytic.spectrum(&p(0.37, 1.1)).unwrap();
    for (a, b) in mid.e_toa_w_m2_um.iter().zip(&direct.e_toa_w_m2_um) {
        assert!((a - b).abs() < 1e-9 * b);
    }
    assert_eq!(
        s.parameter_names(),
        vec!["aerosol.aot550", "atmosphere.water_vapour_g_cm2"]
    );
}

#[test]
fn leave_one_out_estimate_tracks_the_true_error() {
    let l = Lut::build(axes(5), &Analytic, LutProvenance::default()).unwrap();
    // Cell middles along the aerosol axis (water on a node): compare estimate and truth for t_dir_down.
    let k = l.keys.iter().position(|k| k == "t_dir_down").unwrap();
    let nw = l.wavelength_nm.len();
    let (mut est_sum, mut true_sum) = (0.0, 0.0);
    for c in 0..4 {
        let aot = 0.1 + 0.2 * c as f64 + 0.1;
        let (s, e) = interp::interpolate(&l, &p(aot, 1.5)).unwrap();
        let truth = Analytic.spectrum(&p(aot, 1.5)).unwrap();
        for w in 0..nw {
            let err = (s.t_dir_down[w] - truth.t_dir_down[w]).abs();
            let est = e.values[k * nw + w];
            assert!(
                est >= 0.3 * err && est <= 5.0 * err + 1e-12,
                "cell {c}, wl {w}: estimate {est:.3e}, true {err:.3e}"
            );
            est_sum += est;
            true_sum += err;
        }
    }
    let ratio = est_sum / true_sum;
    eprintln!("leave-one-out estimate / true error (t_dir_down, aerosol cell middles): {ratio:.2}");
    assert!((0.5..3.0).contains(&ratio), "{ratio}");
    // On a node the estimate is zero.
    let (_, e) = interp::interpolate(&l, &p(0.3, 1.5)).unwrap();
    assert!(e.values.iter().all(|v| *v < 1e-12));
}

#[test]
fn save_load_round_trip_and_numpy_layout() {
    let l = Lut::build(
        axes(3),
        &Analytic,
        LutProvenance {
            backend: "analytic".into(),
            ..Default::default()
        },
    )
    .unwrap();
    let d = tempfile::tempdir().unwrap();
    let dir = d.path().join("t.lut");
    format::save(&l, &dir).unwrap();
    let back = format::load(&dir).unwrap();
    assert_eq!(back, l);
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("lut.json")).unwrap()).unwrap();
    assert_eq!(m["format"], "chimes-lut");
    assert_eq!(m["data"]["shape"], serde_json::json!([3, 4, 17, 7]));
    assert_eq!(m["units"]["path_radiance_w_m2_sr_um"], "W m-2 sr-1 um-1");
    assert_eq!(m["axes"][1]["unit"], "g cm-2");
    let raw = std::fs::read(dir.join("data.npy")).unwrap();
    assert_eq!(&raw[..6], b"\x93NUMPY");
    // A damaged manifest is an error naming the file.
    std::fs::write(dir.join("lut.json"), "{ \"format\": 1 ").unwrap();
    let e = format::load(&dir).unwrap_err().to_string();
    assert!(e.contains("lut.json") && e.contains("line"), "{e}");
}

#[test]
fn errors_outside_unknown_missing() {
    let l = Lut::build(axes(3), &Analytic, LutProvenance::default()).unwrap();
    let s = LutSource {
        name: "t".into(),
        lut: l,
    };
    assert!(
        s.spectrum(&p(0.95, 1.0))
            .unwrap_err()
            .to_string()
            .contains("outside")
    );
    assert!(
        s.spectrum(&[("aerosol.aot550".into(), 0.2)])
            .unwrap_err()
            .to_string()
            .contains("missing")
    );
    let mut q = p(0.2, 1.0);
    q.push(("cloud.base_km".into(), 1.0));
    assert!(
        s.spectrum(&q)
            .unwrap_err()
            .to_string()
            .contains("not an axis")
    );
    assert!(
        Lut::from_spectra(
            vec![Axis {
                name: "a".into(),
                unit: "1".into(),
                values: vec![1.0, 1.0]
            }],
            &[],
            LutProvenance::default()
        )
        .is_err()
    );
}

#[test]
fn zero_axis_table_is_a_fixed_spectrum() {
    let a = Analytic.spectrum(&[]).unwrap();
    let l = Lut::from_spectra(vec![], std::slice::from_ref(&a), LutProvenance::default()).unwrap();
    let (s, e) = interp::interpolate(&l, &[]).unwrap();
    assert_eq!(s, a);
    assert!(e.values.iter().all(|v| *v == 0.0));
}

#[test]
fn lut_serves_the_panel_fit() {
    // `chimes::fit::AtmosphereSource` is the same trait as `chimes::sources::AtmosphereSource`.
    use chimes::fit::AtmosphereSource as FitSource;
    let l = Lut::build(axes(3), &Analytic, LutProvenance::default()).unwrap();
    let s = LutSource {
        name: "t".into(),
        lut: l,
    };
    let a = FitSource::spectrum(&s, &p(0.5, 2.5)).unwrap();
    assert_eq!(a, AtmosphereSource::spectrum(&s, &p(0.5, 2.5)).unwrap());
    assert_eq!(s.get_param("aerosol.aot550").unwrap(), 0.5);
    assert!(s.get_param("cloud.base_km").is_err());
    assert_eq!(FitSource::wavelength_nm(&s).unwrap().len(), 7);
}
