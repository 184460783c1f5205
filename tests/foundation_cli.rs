//! The `chimes bands`, `convolve` and `envi` commands, run as a binary: results, and every bad-input
//! case of issue 2 ending in a one-line error that names the file and the field, with a non-zero exit.
mod cli_common;
use cli_common::{assert_error, chimes, write};

/// `chimes convolve SPEC --bands hyspex [EXTRA…] --out /tmp/never.csv` (the bad-input cases never write).
fn convolve_hyspex(spec: &str, extra: &[&str]) -> std::process::Output {
    let mut args = vec!["convolve", spec, "--bands", "hyspex"];
    args.extend_from_slice(extra);
    args.extend_from_slice(&["--out", "/tmp/never.csv"]);
    chimes(&args)
}

/// `chimes bands --envi HDR`.
fn bands_envi(hdr: &str) -> std::process::Output {
    chimes(&["bands", "--envi", hdr])
}

const HDR: &str = "ENVI\nsamples = 2\nlines = 1\nbands = 3\nheader offset = 0\ndata type = 4\ninterleave = bsq\nbyte order = 0\n";

#[test]
fn bands_export_reads_back_as_the_preset() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("hyspex.csv");
    let o = chimes(&["bands", "hyspex", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let back = chimes::bands::BandSet::from_csv(&out).unwrap();
    let preset = chimes::bands::BandSet::preset("hyspex").unwrap();
    assert_eq!(back.bands, preset.bands);
}

#[test]
fn convolve_of_a_linear_spectrum_gives_values_at_band_centres() {
    let dir = tempfile::tempdir().unwrap();
    let spec = write(
        dir.path(),
        "lin.csv",
        "# linear\nwavelength_um,radiance_w_m2_sr_um,other\n0.3,1,5\n2.6,2,5\n",
    );
    let out = dir.path().join("conv.csv");
    let o = chimes(&[
        "convolve",
        &spec,
        "--bands",
        "hyspex-swir",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let t = chimes::io::spectra_csv::SpectraTable::read(&out).unwrap();
    let r = t.column("radiance_w_m2_sr_um").unwrap();
    assert_eq!(r.len(), 288);
    for (v, c) in r.iter().zip(&t.wavelength_nm) {
        assert!((v - (1.0 + (c - 300.0) / 2300.0)).abs() < 1e-9);
    }
    assert!(
        t.column("other")
            .unwrap()
            .iter()
            .all(|v| (v - 5.0).abs() < 1e-12)
    );
}

#[test]
fn missing_file_names_the_file() {
    let o = chimes(&[
        "convolve",
        "/no/such/spectrum.csv",
        "--bands",
        "hyspex",
        "--out",
        "/tmp/never.csv",
    ]);
    assert_error(&o, &["/no/such/spectrum.csv", "No such file"]);
    let o = chimes(&["bands", "--table", "/no/such/table.csv"]);
    assert_error(&o, &["/no/such/table.csv"]);
    let o = chimes(&[
        "convolve",
        "/no/such/spectrum.csv",
        "--bands",
        "/no/such/bands.csv",
        "--out",
        "/tmp/x.csv",
    ]);
    assert_error(&o, &["/no/such/bands.csv", "neither a band preset"]);
}

#[test]
fn malformed_envi_header_names_file_and_key() {
    let dir = tempfile::tempdir().unwrap();
    let h = write(
        dir.path(),
        "bad.hdr",
        &HDR.replace("interleave = bsq", "interleave = zigzag"),
    );
    assert_error(&bands_envi(&h), &["bad.hdr", "interleave", "zigzag"]);
    let h = write(
        dir.path(),
        "nolist.hdr",
        &format!("{HDR}wavelength = {{400, 500, 600\n"),
    );
    assert_error(
        &bands_envi(&h),
        &["nolist.hdr", "wavelength", "unterminated"],
    );
    let h = write(
        dir.path(),
        "nokey.hdr",
        "ENVI\nsamples = 2\nlines = 1\nbands 3\n",
    );
    assert_error(
        &chimes(&["envi", "info", &h]),
        &["nokey.hdr", "line 4", "key = value"],
    );
    let h = write(
        dir.path(),
        "nofwhm.hdr",
        &format!("{HDR}wavelength = {{400, 500, 600}}\n"),
    );
    assert_error(&bands_envi(&h), &["nofwhm.hdr", "fwhm"]);
    assert!(
        chimes(&["bands", "--envi", &h, "--fwhm", "10"])
            .status
            .success()
    );
}

#[test]
fn wrong_units_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let h = write(
        dir.path(),
        "units.hdr",
        &format!(
            "{HDR}wavelength units = Wavenumber\nwavelength = {{25000, 20000, 15000}}\nfwhm = {{1, 1, 1}}\n"
        ),
    );
    assert_error(
        &bands_envi(&h),
        &["units.hdr", "wavelength units", "Wavenumber"],
    );
    let s = write(
        dir.path(),
        "mm.csv",
        "wavelength_mm,reflectance\n0.4,0.1\n0.5,0.2\n",
    );
    assert_error(
        &convolve_hyspex(&s, &[]),
        &["mm.csv", "no wavelength column", "wavelength_mm"],
    );
    let t = write(dir.path(), "bt.csv", "centre_mm,fwhm_nm\n500,5\n");
    assert_error(
        &chimes(&["bands", "--table", &t]),
        &["bt.csv", "not a band table"],
    );
}

#[test]
fn nan_in_data_names_the_line_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let s = write(
        dir.path(),
        "nan.csv",
        "# c\nwavelength_nm,radiance_w_m2_sr_um\n400,1\n401,NaN\n402,1\n",
    );
    assert_error(
        &convolve_hyspex(&s, &[]),
        &["nan.csv", "line 4", "radiance_w_m2_sr_um"],
    );
    let t = write(
        dir.path(),
        "nanband.csv",
        "band,centre_nm,fwhm_nm\n1,500,5\n2,510,nan\n",
    );
    assert_error(
        &chimes(&["bands", "--table", &t]),
        &["nanband.csv", "line 3", "fwhm_nm"],
    );
    let h = write(
        dir.path(),
        "nanw.hdr",
        &format!("{HDR}wavelength = {{400, nan, 600}}\n"),
    );
    assert_error(&bands_envi(&h), &["nanw.hdr", "wavelength", "item 2"]);
}

#[test]
fn mismatched_band_counts_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let h = write(
        dir.path(),
        "count.hdr",
        &format!("{HDR}wavelength = {{400, 500}}\n"),
    );
    assert_error(
        &bands_envi(&h),
        &["count.hdr", "wavelength", "2 values for 3 bands"],
    );
    let h = write(
        dir.path(),
        "fcount.hdr",
        &format!("{HDR}wavelength = {{400, 500, 600}}\nfwhm = {{5, 5, 5, 5}}\n"),
    );
    assert_error(
        &bands_envi(&h),
        &["fcount.hdr", "fwhm", "4 values for 3 bands"],
    );
    let s = write(
        dir.path(),
        "ragged.csv",
        "wavelength_nm,r\n400,1\n401,2,3\n",
    );
    assert_error(
        &convolve_hyspex(&s, &[]),
        &["ragged.csv", "line 3", "3 fields"],
    );
    // A cube whose data file is shorter than the header says.
    let h = write(dir.path(), "short.hdr", HDR);
    std::fs::write(dir.path().join("short.img"), [0u8; 8]).unwrap();
    assert_error(
        &chimes(&["envi", "info", &h]),
        &["short.img", "8 bytes", "24 bytes"],
    );
}

#[test]
fn spectrum_not_covering_the_bands_names_the_band() {
    let dir = tempfile::tempdir().unwrap();
    let s = write(
        dir.path(),
        "vis.csv",
        "wavelength_nm,reflectance\n400,0.1\n1000,0.2\n",
    );
    assert_error(
        &convolve_hyspex(&s, &[]),
        &["vis.csv", "band 164", "covers 99.6 %"],
    );
    let s2 = write(
        dir.path(),
        "cols.csv",
        "wavelength_nm,reflectance\n300,0.1\n2600,0.2\n",
    );
    assert_error(
        &convolve_hyspex(&s2, &["--column", "radiance"]),
        &["cols.csv", "radiance", "no such column"],
    );
}

#[test]
fn envi_pixel_and_convert_work_and_check_indices() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = chimes::io::envi::EnviHeader::new(
        2,
        1,
        3,
        chimes::io::envi::DataType::F32,
        chimes::io::envi::Interleave::Bsq,
    );
    h.wavelength_nm = Some(vec![500.0, 600.0, 700.0]);
    let hdr = dir.path().join("c.hdr");
    chimes::io::envi::write_cube_bip(&hdr, h, &[1.0, 2.0, 3.0, 4.5, 5.5, 6.5]).unwrap();
    let csv = dir.path().join("p.csv");
    let o = chimes(&[
        "envi",
        "pixel",
        hdr.to_str().unwrap(),
        "--row",
        "0",
        "--col",
        "1",
        "--out",
        csv.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let t = chimes::io::spectra_csv::SpectraTable::read(&csv).unwrap();
    assert_eq!(t.column("value").unwrap(), vec![4.5, 5.5, 6.5]);
    assert_error(
        &chimes(&[
            "envi",
            "pixel",
            hdr.to_str().unwrap(),
            "--row",
            "1",
            "--col",
            "0",
            "--out",
            csv.to_str().unwrap(),
        ]),
        &["c.hdr", "row 1"],
    );
    let out = dir.path().join("d.hdr");
    let o = chimes(&[
        "envi",
        "convert",
        hdr.to_str().unwrap(),
        out.to_str().unwrap(),
        "--interleave",
        "bip",
        "--data-type",
        "2",
        "--byte-order",
        "big",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let d = chimes::io::envi::EnviCube::open(&out).unwrap();
    // Integer output rounds to nearest, halves away from zero.
    assert_eq!(d.pixel_spectrum(0, 1).unwrap(), vec![5.0, 6.0, 7.0]);
    assert_eq!(d.header.interleave, chimes::io::envi::Interleave::Bip);
}
