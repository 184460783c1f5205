//! The view of a radiance cube the comparison needs: its shape, band centres, no-data value and rows
//! read one at a time in band-interleaved-by-pixel order, so a cube larger than memory can be compared.
use crate::error::{ChimesError, Result};
use crate::io::envi::EnviCube;

/// A hyperspectral cube read row by row (`Sync` so the two cubes can be analysed in parallel).
pub trait SpectralCube: Sync {
    /// Name used in messages (normally the header path).
    fn label(&self) -> String;
    /// Number of image rows (lines).
    fn rows(&self) -> usize;
    /// Number of image columns (samples).
    fn cols(&self) -> usize;
    /// Number of bands.
    fn bands(&self) -> usize;
    /// Band centres in nm, when known.
    fn wavelength_nm(&self) -> Option<Vec<f64>>;
    /// Value marking a pixel without data (ENVI `data ignore value`), if any.
    fn ignore_value(&self) -> Option<f64> {
        None
    }
    /// Read image row `row` into `out` as `cols × bands` values, pixel-interleaved:
    /// `out[col * bands + band]`.
    fn read_row(&self, row: usize, out: &mut [f64]) -> Result<()>;
}

/// An in-memory cube (pixel-interleaved), for small scenes and tests.
#[derive(Debug, Clone, PartialEq)]
pub struct MemCube {
    /// Name used in messages.
    pub label: String,
    pub rows: usize,
    pub cols: usize,
    pub bands: usize,
    /// Band centres, nm.
    pub wavelength_nm: Option<Vec<f64>>,
    /// No-data value.
    pub ignore_value: Option<f64>,
    /// `[(row * cols + col) * bands + band]`.
    pub data_bip: Vec<f64>,
}

impl MemCube {
    /// Build and check the data length.
    pub fn new(
        label: impl Into<String>,
        (rows, cols, bands): (usize, usize, usize),
        wavelength_nm: Option<Vec<f64>>,
        data_bip: Vec<f64>,
    ) -> Result<Self> {
        let label = label.into();
        if rows == 0 || cols == 0 || bands == 0 || data_bip.len() != rows * cols * bands {
            return Err(ChimesError::invalid(
                label,
                format!(
                    "{} values for {rows} rows × {cols} columns × {bands} bands",
                    data_bip.len()
                ),
            ));
        }
        if let Some(w) = &wavelength_nm
            && w.len() != bands
        {
            return Err(ChimesError::invalid(
                label,
                format!("{} wavelengths for {bands} bands", w.len()),
            ));
        }
        Ok(Self {
            label,
            rows,
            cols,
            bands,
            wavelength_nm,
            ignore_value: None,
            data_bip,
        })
    }

    /// Build a cube from a function of (row, col, band).
    pub fn from_fn(
        label: impl Into<String>,
        (rows, cols, bands): (usize, usize, usize),
        wavelength_nm: Option<Vec<f64>>,
        f: impl Fn(usize, usize, usize) -> f64,
    ) -> Result<Self> {
        let mut data = Vec::with_capacity(rows * cols * bands);
        for r in 0..rows {
            for c in 0..cols {
                for b in 0..bands {
                    data.push(f(r, c, b));
                }
            }
        }
        Self::new(label, (rows, cols, bands), wavelength_nm, data)
    }
}

impl SpectralCube for MemCube {
    fn label(&self) -> String {
        self.label.clone()
    }
    fn rows(&self) -> usize {
        self.rows
    }
    fn cols(&self) -> usize {
        self.cols
    }
    fn bands(&self) -> usize {
        self.bands
    }
    fn wavelength_nm(&self) -> Option<Vec<f64>> {
        self.wavelength_nm.clone()
    }
    fn ignore_value(&self) -> Option<f64> {
        self.ignore_value
    }
    fn read_row(&self, row: usize, out: &mut [f64]) -> Result<()> {
        let n = self.cols * self.bands;
        if row >= self.rows || out.len() != n {
            return Err(ChimesError::invalid(
                self.label.clone(),
                format!(
                    "row {row} of {} requested into a buffer of {}",
                    self.rows,
                    out.len()
                ),
            ));
        }
        out.copy_from_slice(&self.data_bip[row * n..(row + 1) * n]);
        Ok(())
    }
}

/// ENVI cubes are read through their memory map, one pixel spectrum at a time.
impl SpectralCube for crate::io::envi::EnviCube {
    fn label(&self) -> String {
        self.hdr_path.display().to_string()
    }
    fn rows(&self) -> usize {
        EnviCube::rows(self)
    }
    fn cols(&self) -> usize {
        EnviCube::cols(self)
    }
    fn bands(&self) -> usize {
        EnviCube::bands(self)
    }
    fn wavelength_nm(&self) -> Option<Vec<f64>> {
        self.header.wavelength_nm.clone()
    }
    fn ignore_value(&self) -> Option<f64> {
        self.header.data_ignore_value
    }
    fn read_row(&self, row: usize, out: &mut [f64]) -> Result<()> {
        let b = EnviCube::bands(self);
        if out.len() != EnviCube::cols(self) * b {
            return Err(ChimesError::invalid(
                self.label(),
                format!(
                    "row buffer of {} values for {} columns × {b} bands",
                    out.len(),
                    EnviCube::cols(self)
                ),
            ));
        }
        for (c, px) in out.chunks_exact_mut(b).enumerate() {
            self.pixel_spectrum_into(row, c, px)?;
        }
        Ok(())
    }
}

/// The bands `keep` of a cube (e.g. the bands both cubes' ENVI `bbl` mark good), in that order.
pub struct BandSubset<'a> {
    inner: &'a dyn SpectralCube,
    keep: Vec<usize>,
}

impl<'a> BandSubset<'a> {
    /// View of `inner` restricted to the band indices `keep` (increasing, each < `inner.bands()`).
    pub fn new(inner: &'a dyn SpectralCube, keep: Vec<usize>) -> Result<Self> {
        if keep.is_empty()
            || keep.windows(2).any(|w| w[0] >= w[1])
            || keep.last().is_some_and(|&b| b >= inner.bands())
        {
            return Err(ChimesError::invalid(
                inner.label(),
                format!(
                    "band subset must be a non-empty increasing list of indices below {}",
                    inner.bands()
                ),
            ));
        }
        Ok(Self { inner, keep })
    }
}

/// The bands marked good (`bbl` = 1) in every one of `bbl` lists (`None` = all good), for `n` bands.
pub fn good_bands(n: usize, bbl: &[Option<&[bool]>]) -> Vec<usize> {
    (0..n)
        .filter(|&b| {
            bbl.iter()
                .all(|l| l.is_none_or(|l| l.get(b).copied().unwrap_or(true)))
        })
        .collect()
}

impl SpectralCube for BandSubset<'_> {
    fn label(&self) -> String {
        self.inner.label()
    }
    fn rows(&self) -> usize {
        self.inner.rows()
    }
    fn cols(&self) -> usize {
        self.inner.cols()
    }
    fn bands(&self) -> usize {
        self.keep.len()
    }
    fn wavelength_nm(&self) -> Option<Vec<f64>> {
        self.inner
            .wavelength_nm()
            .map(|w| self.keep.iter().map(|&b| w[b]).collect())
    }
    fn ignore_value(&self) -> Option<f64> {
        self.inner.ignore_value()
    }
    fn read_row(&self, row: usize, out: &mut [f64]) -> Result<()> {
        let (nb, cols) = (self.inner.bands(), self.inner.cols());
        if out.len() != cols * self.keep.len() {
            return Err(ChimesError::invalid(
                self.label(),
                format!(
                    "row buffer of {} values for {cols} columns × {} bands",
                    out.len(),
                    self.keep.len()
                ),
            ));
        }
        let mut full = vec![0.0; cols * nb];
        self.inner.read_row(row, &mut full)?;
        for (c, px) in out.chunks_exact_mut(self.keep.len()).enumerate() {
            for (o, &b) in px.iter_mut().zip(&self.keep) {
                *o = full[c * nb + b];
            }
        }
        Ok(())
    }
}
