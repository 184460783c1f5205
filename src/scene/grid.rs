//! Raster grids from files (DEMs and material maps): CSV — either a plain grid of numbers (one image row
//! per line) or a long table with `row`, `col` and a value column — NumPy `.npy` 2-D arrays and ENVI
//! rasters (band 0). Row 0 is the northern edge.
use crate::error::{ChimesError, Result};
use std::path::Path;

/// A row-major grid of values.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    pub nx: usize,
    pub ny: usize,
    pub values: Vec<f64>,
}

/// Read a grid, choosing the reader by extension (`.csv`/`.txt`, `.npy`, `.hdr` ENVI band 0).
pub fn read_grid(path: &Path) -> Result<Grid> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    match ext.as_str() {
        "npy" => read_npy(path),
        "csv" | "txt" | "asc" => read_csv_grid(path),
        "hdr" | "img" | "dat" | "bsq" | "bil" | "bip" => read_envi_grid(path),
        _ => Err(ChimesError::invalid(
            "grid",
            format!(
                "{}: unsupported raster format (expected .csv, .txt, .npy or ENVI .hdr)",
                path.display()
            ),
        )),
    }
}

/// Band 0 of an ENVI raster; the header's `data ignore value` cells become NaN (filled like CSV gaps).
fn read_envi_grid(path: &Path) -> Result<Grid> {
    let cube = crate::io::envi::EnviCube::open(path)?;
    let values = cube
        .band_image(0)?
        .into_iter()
        .map(|v| if cube.is_ignored(v) { f64::NAN } else { v })
        .collect();
    Ok(Grid {
        nx: cube.cols(),
        ny: cube.rows(),
        values,
    })
}

fn read_npy(path: &Path) -> Result<Grid> {
    use ndarray::Array2;
    use ndarray_npy::read_npy;
    let conv = |a: Array2<f64>| {
        let (ny, nx) = a.dim();
        Grid {
            nx,
            ny,
            values: a.iter().copied().collect(),
        }
    };
    if let Ok(a) = read_npy::<_, Array2<f64>>(path) {
        return Ok(conv(a));
    }
    if let Ok(a) = read_npy::<_, Array2<f32>>(path) {
        return Ok(conv(a.mapv(|v| v as f64)));
    }
    if let Ok(a) = read_npy::<_, Array2<i64>>(path) {
        return Ok(conv(a.mapv(|v| v as f64)));
    }
    if let Ok(a) = read_npy::<_, Array2<i32>>(path) {
        return Ok(conv(a.mapv(|v| v as f64)));
    }
    if let Ok(a) = read_npy::<_, Array2<u16>>(path) {
        return Ok(conv(a.mapv(|v| v as f64)));
    }
    match read_npy::<_, Array2<u8>>(path) {
        Ok(a) => Ok(conv(a.mapv(|v| v as f64))),
        Err(e) => Err(ChimesError::format(
            path,
            "npy header",
            format!("a 2-D array of f64/f32/i64/i32/u16/u8 expected: {e}"),
        )),
    }
}

/// Parse CSV grid text: a long table (header with `row`, `col` and one of `value_names`) or a plain grid.
pub fn parse_csv_grid(text: &str, path: &Path) -> Result<Grid> {
    let lines: Vec<(usize, &str)> = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'))
        .collect();
    let Some(&(hline, header)) = lines.first() else {
        return Err(ChimesError::format(path, "file", "no data"));
    };
    let split = |l: &str| -> Vec<String> {
        if l.contains(',') {
            l.split(',').map(|s| s.trim().to_string()).collect()
        } else {
            l.split_whitespace().map(str::to_string).collect()
        }
    };
    let head = split(header);
    let is_long = head.iter().any(|h| h.eq_ignore_ascii_case("row"))
        && head.iter().any(|h| h.eq_ignore_ascii_case("col"));
    if is_long {
        let find = |n: &str| head.iter().position(|h| h.eq_ignore_ascii_case(n));
        let (ir, ic) = (find("row").unwrap_or(0), find("col").unwrap_or(1));
        let iv = head
            .iter()
            .enumerate()
            .rposition(|(i, h)| {
                i != ir
                    && i != ic
                    && !h.to_ascii_lowercase().contains("lon")
                    && !h.to_ascii_lowercase().contains("lat")
            })
            .ok_or_else(|| {
                ChimesError::format(
                    path,
                    format!("line {hline}"),
                    "no value column beside row and col",
                )
            })?;
        let mut cells = Vec::new();
        let (mut nx, mut ny) = (0usize, 0usize);
        for &(ln, l) in &lines[1..] {
            let f = split(l);
            let get = |i: usize| f.get(i).map(String::as_str).unwrap_or("");
            let r: usize = get(ir).parse().map_err(|_| {
                ChimesError::format(path, format!("line {ln}"), "row must be an integer")
            })?;
            let c: usize = get(ic).parse().map_err(|_| {
                ChimesError::format(path, format!("line {ln}"), "col must be an integer")
            })?;
            let v = match get(iv) {
                "" | "nan" | "NaN" => f64::NAN,
                s => s.parse().map_err(|_| {
                    ChimesError::format(
                        path,
                        format!("line {ln} column \"{}\"", head[iv]),
                        format!("\"{s}\" is not a number"),
                    )
                })?,
            };
            nx = nx.max(c + 1);
            ny = ny.max(r + 1);
            cells.push((r, c, v));
        }
        let mut values = vec![f64::NAN; nx * ny];
        for (r, c, v) in cells {
            values[r * nx + c] = v;
        }
        return Ok(Grid { nx, ny, values });
    }
    let mut values = Vec::new();
    let mut nx = 0;
    for &(ln, l) in &lines {
        let row: Vec<f64> = split(l)
            .iter()
            .map(|s| {
                s.parse::<f64>().map_err(|_| {
                    ChimesError::format(
                        path,
                        format!("line {ln}"),
                        format!("\"{s}\" is not a number"),
                    )
                })
            })
            .collect::<Result<_>>()?;
        if nx == 0 {
            nx = row.len();
        } else if row.len() != nx {
            return Err(ChimesError::format(
                path,
                format!("line {ln}"),
                format!("{} values, the first row has {nx}", row.len()),
            ));
        }
        values.extend(row);
    }
    let ny = lines.len();
    Ok(Grid { nx, ny, values })
}

fn read_csv_grid(path: &Path) -> Result<Grid> {
    let text = std::fs::read_to_string(path).map_err(|e| ChimesError::io(path, e))?;
    parse_csv_grid(&text, path)
}

impl Grid {
    /// Replace NaN values with `fill` and return how many were replaced.
    pub fn fill_nan(&mut self, fill: f64) -> usize {
        let mut n = 0;
        for v in &mut self.values {
            if v.is_nan() {
                *v = fill;
                n += 1;
            }
        }
        n
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plain_and_long_csv_grids() {
        let p = Path::new("t.csv");
        let g = parse_csv_grid("# c\n1, 2, 3\n4,5,6\n", p).unwrap();
        assert_eq!((g.nx, g.ny), (3, 2));
        assert_eq!(g.values, vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        let g = parse_csv_grid(
            "lon_deg,lat_deg,row,col,elevation_m\n5,50,0,0,\n5,50,0,1,7\n5,50,1,0,8\n5,50,1,1,9\n",
            p,
        )
        .unwrap();
        assert_eq!((g.nx, g.ny), (2, 2));
        assert!(g.values[0].is_nan());
        assert_eq!(&g.values[1..], &[7.0, 8.0, 9.0]);
        assert!(parse_csv_grid("1,2\n3\n", p).is_err());
    }
}
