//! The discrete-ordinate solver: Fourier-mode loop, boundary-condition system, fluxes, radiances at
//! user angles and levels, and the intensity corrections. See the crate docs for the method.
use crate::RtError;
use crate::bvp::{BlockSweep, BoundarySystem};
use crate::correction;
use crate::dense::{ACC_MAX, Dim, accumulate, dot, with_streams};
use crate::homogeneous::{LayerMode, ModeGeometry, split_parity, transpose_parity};
use crate::integrate::{LayerSource, Segment, segment_source};
use crate::legendre::{AssocLegendreTable, LegendreTable};
use crate::phase::ScaledLayer;
use crate::problem::{OutputMode, Problem, Solution};
use crate::quadrature::double_gauss;
use std::f64::consts::PI;

/// `|1 - k μ0|` below which the beam is resonant with a homogeneous solution (e.g. `μ0` equal to a
/// quadrature node in a non-scattering layer); `μ0` of the discrete solution is then moved by
/// [`RESONANCE_SHIFT`] (relative), which changes the results by about that much.
const RESONANCE_TOL: f64 = 1e-7;
const RESONANCE_SHIFT: f64 = 3e-7;
/// Aureole half-width for the IMS correction, degrees (DISORT's `dtheta`).
const AUREOLE_DEG: f64 = 10.0;

/// A reusable solver: holds the quadrature and every work buffer, so repeated solves of problems of the
/// same size do not allocate on the heap beyond the small dense eigen/LU matrices.
#[derive(Debug, Default)]
pub struct Solver {
    nn: usize,
    mu: Vec<f64>,
    c: Vec<f64>,
    layers: Vec<ScaledLayer>,
    /// Unscaled and scaled cumulative optical depth at layer boundaries.
    tauc: Vec<f64>,
    taucp: Vec<f64>,
    /// Per level: layer index and scaled depth.
    lev_layer: Vec<usize>,
    lev_taup: Vec<f64>,
    modes: Vec<LayerMode>,
    x: Vec<f64>,
    lam: Vec<f64>,
    lam0: Vec<f64>,
    lam_u: Vec<f64>,
    /// Parity-split Legendre tables of the current mode (see [`ModeGeometry`]), at the quadrature
    /// nodes, at `-μ0` and at the user angles (`2 nh` per direction).
    nh: usize,
    lam_par: Vec<f64>,
    lam0_par: Vec<f64>,
    lam_u_par: Vec<f64>,
    lam_par_t: Vec<f64>,
    /// `(c_i / μ_i)^½` and `(c_i μ_i)^½`.
    qs: Vec<f64>,
    qv: Vec<f64>,
    amp: Vec<f64>,
    /// Per layer: hemispheric moments of the solution columns ([`column_fluxes`](Self::column_fluxes)).
    colflux: Vec<f64>,
    /// `nn` ones (the exponentials at the near end of a segment).
    ones: Vec<f64>,
    below: Vec<f64>,
    /// Per layer: source integral and transmission of the whole layer along the current direction.
    whole: Vec<(f64, f64)>,
    pl: Vec<f64>,
    pl_mu: Vec<f64>,
    pl_mu0: Vec<f64>,
    legendre: LegendreTable,
    assoc: AssocLegendreTable,
    phasa: Vec<f64>,
    rcol: Vec<f64>,
    sweep: BlockSweep,
    col_top: Vec<f64>,
    col_bot: Vec<f64>,
    b_top: Vec<f64>,
    b_bot: Vec<f64>,
    jump: Vec<f64>,
    seg_exp: SegmentExps,
    /// If true, the TMS/IMS intensity corrections are skipped (DISORT's `intensity_correction = false`).
    no_intensity_correction: bool,
    /// Per user angle and layer: TMS weight folded into the mode-0 beam source (not [`OutputMode::Full`]).
    tms_w: Vec<f64>,
    /// Per user angle and layer: the raw source amplitudes of
    /// [`user_intensities`](Self::user_intensities), with the projections
    /// `Σ_l w_l Λ_l(μ_u) Λ_l(±μ_i)` they are made of.
    amp_raw: Vec<f64>,
    /// The mode `m`, `nstr`, `μ0` and user angles the Legendre tables of
    /// [`mode_geometry`](Self::mode_geometry) hold (repeated solves of the same geometry, e.g. one
    /// per wavelength, reuse them).
    geo_key: Option<(usize, usize, u64)>,
    geo_umu: Vec<f64>,
}

impl Solver {
    /// A solver with empty buffers.
    pub fn new() -> Self {
        Self::default()
    }

    /// Switches the Nakajima–Tanaka TMS/IMS intensity corrections on (the default) or off. Off, the
    /// radiances are those of the delta-M scaled problem alone, as DISORT's
    /// `intensity_correction = false`; fluxes do not change.
    pub fn set_intensity_correction(&mut self, on: bool) {
        self.no_intensity_correction = !on;
    }

    /// Solves `p`.
    pub fn solve(&mut self, p: &Problem) -> Result<Solution, RtError> {
        let mut out = Solution::default();
        self.solve_into(p, &mut out)?;
        Ok(out)
    }

    /// Solves `p` into `out`, reusing its vectors.
    pub fn solve_into(&mut self, p: &Problem, out: &mut Solution) -> Result<(), RtError> {
        self.solve_albedos_into(p, &[p.albedo], std::slice::from_mut(out))
    }

    /// Solves `p` for several Lambertian ground albedos at once (`p.albedo` is ignored): one solution per
    /// albedo. The layer eigen-solutions and every azimuthal mode `m >= 1` do not depend on the ground,
    /// so each extra albedo costs only a mode-0 boundary solve and radiance integration.
    pub fn solve_albedos(
        &mut self,
        p: &Problem,
        albedos: &[f64],
    ) -> Result<Vec<Solution>, RtError> {
        let mut outs = vec![Solution::default(); albedos.len()];
        self.solve_albedos_into(p, albedos, &mut outs)?;
        Ok(outs)
    }

    /// [`solve_albedos`](Self::solve_albedos) into existing solutions (`outs.len() == albedos.len()`).
    pub fn solve_albedos_into(
        &mut self,
        p: &Problem,
        albedos: &[f64],
        outs: &mut [Solution],
    ) -> Result<(), RtError> {
        p.validate()?;
        if outs.len() != albedos.len() {
            return Err(RtError::Invalid {
                field: "albedos".into(),
                message: format!(
                    "{} albedos but {} output solutions",
                    albedos.len(),
                    outs.len()
                ),
            });
        }
        for (i, &a) in albedos.iter().enumerate() {
            if !(0.0..=1.0).contains(&a) {
                return Err(RtError::Invalid {
                    field: format!("albedos[{i}]"),
                    message: format!("Lambertian albedo must be in [0, 1], got {a}"),
                });
            }
        }
        self.setup(p);
        let nl = p.layers.len();
        let nlev = p.utau.len();
        let want_uu = p.mode != OutputMode::FluxesOnly;
        let nphi = if p.mode == OutputMode::Full {
            p.phi_deg.len()
        } else {
            p.phi_deg.len().max(1)
        };
        let azimuth_free = p.fbeam == 0.0 || p.umu0 == 1.0 || p.umu.iter().all(|u| u.abs() == 1.0);
        let mmax = if p.mode == OutputMode::Full && !azimuth_free {
            p.nstr - 1
        } else {
            0
        };

        // without azimuth dependence the TMS term is folded into the mode-0 beam source
        let fold_tms =
            want_uu && p.mode != OutputMode::Full && p.fbeam > 0.0 && !self.no_intensity_correction;
        if fold_tms {
            self.corrections(p, None);
        }
        let mut umu0e = p.umu0;
        let mut attempt = 0;
        'attempt: loop {
            for out in outs.iter_mut() {
                reset(&mut out.rfldir, nlev);
                reset(&mut out.rfldn, nlev);
                reset(&mut out.flup, nlev);
                reset(&mut out.uavg, nlev);
                out.uu
                    .resize_with(if want_uu { p.umu.len() } else { 0 }, Vec::new);
                for row in out.uu.iter_mut() {
                    row.resize_with(nlev, Vec::new);
                    for col in row.iter_mut() {
                        reset(col, nphi);
                    }
                }
            }
            for m in 0..=mmax {
                self.mode_geometry(p, m, umu0e);
                let geo = ModeGeometry {
                    m,
                    nn: self.nn,
                    nstr: p.nstr,
                    mu: &self.mu,
                    c: &self.c,
                    s: &self.qs,
                    v: &self.qv,
                    lam: &self.lam,
                    lam0: &self.lam0,
                    nh: self.nh,
                    lam_par: &self.lam_par,
                    lam0_par: &self.lam0_par,
                    lam_par_t: &self.lam_par_t,
                };
                for (lm, sl) in self.modes[..nl].iter_mut().zip(&self.layers) {
                    lm.eigenproblem(&geo, sl.ssa_s, &sl.chi_s)?;
                }
                // the eigen-solutions of consecutive layers in pairs (interleaved, same results)
                for pair in self.modes[..nl].chunks_mut(2) {
                    match pair {
                        [a, b] => a.decompose_pair(b, &geo)?,
                        [a] => a.decompose(&geo)?,
                        _ => {}
                    }
                }
                for lc in 0..nl {
                    let sl = &self.layers[lc];
                    let res = self.modes[lc].solutions(&geo, sl.ssa_s, umu0e)?;
                    let scatters = sl.ssa_s > 0.0;
                    if p.fbeam > 0.0 && scatters && res < RESONANCE_TOL && attempt < 3 {
                        attempt += 1;
                        umu0e = if p.umu0 * (1.0 + RESONANCE_SHIFT * attempt as f64) <= 1.0 {
                            p.umu0 * (1.0 + RESONANCE_SHIFT * attempt as f64)
                        } else {
                            p.umu0 * (1.0 - RESONANCE_SHIFT * attempt as f64)
                        };
                        continue 'attempt;
                    }
                    self.modes[lc].particular(&geo, p.fbeam, umu0e)?;
                }
                self.segment_exponentials(p, umu0e);
                if m == 0 {
                    self.column_fluxes(nl);
                }
                for (ia, (out, &albedo)) in outs.iter_mut().zip(albedos).enumerate() {
                    // the ground enters only mode 0: higher modes are solved once
                    if m == 0 || ia == 0 {
                        self.boundary_system(p, m, umu0e, albedo)?;
                    }
                    if m == 0 {
                        self.fluxes(p, out);
                    }
                    if want_uu {
                        self.user_intensities(p, m, umu0e, albedo, out, ia > 0);
                    }
                }
            }
            break;
        }
        if want_uu && p.fbeam > 0.0 && !self.no_intensity_correction {
            let (first, rest) = outs.split_at_mut(1);
            let before: Vec<Vec<Vec<f64>>> = if rest.is_empty() {
                Vec::new()
            } else {
                first[0].uu.clone()
            };
            self.corrections(p, Some(&mut first[0]));
            // the corrections do not depend on the ground: add the same increments to the others
            for out in rest.iter_mut() {
                for (iu, row) in out.uu.iter_mut().enumerate() {
                    for (lu, col) in row.iter_mut().enumerate() {
                        for (j, v) in col.iter_mut().enumerate() {
                            *v += first[0].uu[iu][lu][j] - before[iu][lu][j];
                        }
                    }
                }
            }
        }
        Ok(())
    }

    fn setup(&mut self, p: &Problem) {
        let nn = p.nstr / 2;
        if self.nn != nn || self.mu.len() != nn {
            let (mu, c) = double_gauss(nn);
            self.qs = (0..nn).map(|i| (c[i] / mu[i]).sqrt()).collect();
            self.qv = (0..nn).map(|i| (c[i] * mu[i]).sqrt()).collect();
            self.mu = mu;
            self.c = c;
            self.nn = nn;
            self.ones = vec![1.0; nn];
        }
        let nl = p.layers.len();
        self.layers.resize_with(nl, ScaledLayer::default);
        self.modes.resize_with(nl, LayerMode::default);
        self.tauc.clear();
        self.taucp.clear();
        self.tauc.push(0.0);
        self.taucp.push(0.0);
        for (sl, l) in self.layers.iter_mut().zip(&p.layers) {
            sl.set(l, p.nstr, p.nmom);
            let (t, tp) = (
                *self.tauc.last().unwrap_or(&0.0),
                *self.taucp.last().unwrap_or(&0.0),
            );
            self.tauc.push(t + sl.dtau);
            self.taucp.push(tp + sl.dtau_s);
        }
        self.lev_layer.clear();
        self.lev_taup.clear();
        for &t in &p.utau {
            let t = t.min(self.tauc[nl]);
            let mut q = 0;
            while q + 1 < nl && t >= self.tauc[q + 1] {
                q += 1;
            }
            let sl = &self.layers[q];
            let tp = self.taucp[q] + (t - self.tauc[q]) * (1.0 - sl.ssa * sl.f);
            self.lev_layer.push(q);
            self.lev_taup
                .push(tp.clamp(self.taucp[q], self.taucp[q + 1]));
        }
    }

    /// Legendre functions of mode `m` at the quadrature nodes, at `-μ0` and at the user angles.
    fn mode_geometry(&mut self, p: &Problem, m: usize, umu0: f64) {
        let nstr = p.nstr;
        let key = Some((m, nstr, umu0.to_bits()));
        if self.geo_key == key && self.geo_umu == p.umu {
            return;
        }
        self.geo_key = key;
        self.geo_umu.clear();
        self.geo_umu.extend_from_slice(&p.umu);
        self.assoc.set(m, nstr - 1);
        self.lam.resize(self.nn * nstr, 0.0);
        for i in 0..self.nn {
            self.assoc
                .eval(self.mu[i], &mut self.lam[i * nstr..(i + 1) * nstr]);
        }
        self.lam0.resize(nstr, 0.0);
        self.assoc.eval(-umu0, &mut self.lam0);
        self.lam_u.resize(p.umu.len() * nstr, 0.0);
        for (iu, &u) in p.umu.iter().enumerate() {
            self.assoc
                .eval(u, &mut self.lam_u[iu * nstr..(iu + 1) * nstr]);
        }
        let nh = (nstr - m).div_ceil(2);
        self.nh = nh;
        for (tab, par, n) in [
            (&self.lam, &mut self.lam_par, self.nn),
            (&self.lam0, &mut self.lam0_par, 1),
            (&self.lam_u, &mut self.lam_u_par, p.umu.len()),
        ] {
            par.resize(2 * nh * n, 0.0);
            for d in 0..n {
                split_parity(
                    &tab[d * nstr..(d + 1) * nstr],
                    m,
                    nh,
                    &mut par[2 * d * nh..2 * (d + 1) * nh],
                );
            }
        }
        transpose_parity(&self.lam_par, self.nn, nh, &mut self.lam_par_t);
    }

    /// Values of all `2nn` solution columns of layer `lc` in all `2nn` directions at the layer top
    /// (`at_top`) or bottom, into `out[d * 2nn + col]`, with the layer exponentials `e^{-k_j Δ}` of
    /// [`segment_exponentials`](Self::segment_exponentials).
    fn column_values(&self, lc: usize, at_top: bool, out: &mut [f64]) {
        with_streams!(self.nn, |nd| self.column_values_sized(lc, at_top, out, nd))
    }

    #[inline(always)]
    fn column_values_sized<D: Dim>(&self, lc: usize, at_top: bool, out: &mut [f64], nd: D) {
        let nn = nd.get();
        let n2 = 2 * nn;
        let lm = &self.modes[lc];
        let e_dl = &self.seg_exp.lay_k[lc * nn..][..nn];
        // row d: the +k columns `G⁺_j(d)`, then the -k columns, which have the hemispheres swapped
        // (rows as `chunks_exact` and `[..nn]`: lengths the compiler knows)
        let gt = &lm.gt[..n2 * nn];
        for (d, orow) in out[..n2 * n2].chunks_exact_mut(n2).enumerate() {
            let ds = if d < nn { d + nn } else { d - nn };
            let (gd, gs) = (&gt[d * nn..][..nn], &gt[ds * nn..][..nn]);
            let (left, right) = orow.split_at_mut(nn);
            // the products in a local array first (see `dense::accumulate`)
            let mut buf = [0.0f64; ACC_MAX];
            let (g, o, c, co) = if at_top {
                (gs, right, gd, left)
            } else {
                (gd, left, gs, right)
            };
            co.copy_from_slice(c);
            if nn <= ACC_MAX {
                for ((b, g), e) in buf[..nn].iter_mut().zip(g).zip(e_dl) {
                    *b = g * e;
                }
                o.copy_from_slice(&buf[..nn]);
            } else {
                for ((r, g), e) in o.iter_mut().zip(g).zip(e_dl) {
                    *r = g * e;
                }
            }
        }
        if lm.conservative {
            let ta = if at_top { 0.0 } else { self.layers[lc].dtau_s };
            for i in 0..nn {
                out[i * n2] = 1.0;
                out[(nn + i) * n2] = 1.0;
                out[i * n2 + nn] = ta + lm.h[i];
                out[(nn + i) * n2 + nn] = ta - lm.h[i];
            }
        }
    }

    /// Builds and solves the boundary-condition system of mode `m` (top, interfaces, Lambertian ground)
    /// by the block sweep of [`bvp`](crate::bvp).
    fn boundary_system(
        &mut self,
        p: &Problem,
        m: usize,
        umu0: f64,
        albedo: f64,
    ) -> Result<(), RtError> {
        let nn = self.nn;
        let n2 = 2 * nn;
        let nb = n2 * n2;
        let nl = p.layers.len();
        let m0 = m == 0;
        let (mut top, mut bot) = (
            std::mem::take(&mut self.col_top),
            std::mem::take(&mut self.col_bot),
        );
        top.resize(nl * nb, 0.0);
        bot.resize(nl * nb, 0.0);
        for lc in 0..nl {
            self.column_values(lc, true, &mut top[lc * nb..(lc + 1) * nb]);
            self.column_values(lc, false, &mut bot[lc * nb..(lc + 1) * nb]);
        }
        // top: downward directions at tau = 0
        let mut b_top = std::mem::take(&mut self.b_top);
        b_top.clear();
        b_top.extend((0..nn).map(|i| if m0 { p.fisot } else { 0.0 } - self.modes[0].z[nn + i]));
        // interfaces: jump of the particular solution
        let mut jump = std::mem::take(&mut self.jump);
        jump.clear();
        for lc in 0..nl.saturating_sub(1) {
            let eb = self.seg_exp.lay_b0[lc + 1];
            let (za, zb) = (&self.modes[lc].z, &self.modes[lc + 1].z);
            jump.extend((0..n2).map(|d| (zb[d] - za[d]) * eb));
        }
        // bottom: upward directions, Lambertian reflection of the diffuse and direct downward flux;
        // reflected part of each column: 2A Σ_l c_l μ_l I(-μ_l) (the same for every upward direction)
        let lc = nl - 1;
        let eb = self.seg_exp.lay_b0[nl];
        let refl = if m0 { 2.0 * albedo } else { 0.0 };
        let mut rcol = std::mem::take(&mut self.rcol);
        rcol.clear();
        rcol.resize(n2, 0.0);
        let tb = &bot[lc * nb..(lc + 1) * nb];
        if refl != 0.0 {
            // Σ_l c_l μ_l (row nn + l) over whole rows, in the order of l (the same sums as column by
            // column)
            let terms = (tb[nn * n2..].chunks_exact(n2).enumerate())
                .map(|(l, row)| (self.c[l] * self.mu[l], row));
            accumulate(&mut rcol[..], terms);
            for v in rcol.iter_mut() {
                *v *= refl;
            }
        }
        let z = &self.modes[lc].z;
        let zr: f64 = if refl != 0.0 {
            refl * (0..nn)
                .map(|l| self.c[l] * self.mu[l] * z[nn + l])
                .sum::<f64>()
        } else {
            0.0
        };
        let direct = if m0 {
            albedo * umu0 * p.fbeam / PI
        } else {
            0.0
        };
        let mut b_bot = std::mem::take(&mut self.b_bot);
        b_bot.clear();
        b_bot.extend((0..nn).map(|i| (direct - (z[i] - zr)) * eb));
        let sys = BoundarySystem {
            nn,
            nl,
            top: &top,
            bottom: &bot,
            b_top: &b_top,
            jump: &jump,
            refl_col: &rcol,
            b_bottom: &b_bot,
        };
        let res = self.sweep.solve(&sys, &mut self.x);
        self.col_top = top;
        self.col_bot = bot;
        self.b_top = b_top;
        self.jump = jump;
        self.rcol = rcol;
        self.b_bot = b_bot;
        res.map_err(|e| RtError::Numerical {
            message: format!(
                "mode {m}: singular boundary-condition system (pivot {})",
                e.0
            ),
        })
    }

    /// Hemispheric moments of every solution column of every layer in mode 0 (the fluxes are linear
    /// in the column amplitudes): per layer, for each `+k_j` column `Σ c_i μ_i G⁺_j(μ_i)` (up),
    /// `Σ c_i μ_i G⁺_j(-μ_i)` (down) and `Σ c_i (G⁺_j(μ_i) + G⁺_j(-μ_i))` (the `-k_j` column has the
    /// hemispheres swapped), and the same three for the beam particular solution `Z`, at
    /// `colflux[lc * (3nn + 3)..]`; the conservative pair is handled in [`level_fluxes`](Self::level_fluxes).
    fn column_fluxes(&mut self, nl: usize) {
        with_streams!(self.nn, |nd| self.column_fluxes_sized(nl, nd))
    }

    #[inline(always)]
    fn column_fluxes_sized<D: Dim>(&mut self, nl: usize, nd: D) {
        let nn = nd.get();
        let stride = 3 * nn + 3;
        self.colflux.clear();
        self.colflux.resize(nl * stride, 0.0);
        for lc in 0..nl {
            let lm = &self.modes[lc];
            let cf = &mut self.colflux[lc * stride..][..stride];
            let (cfu, rest) = cf.split_at_mut(nn);
            let (cfd, rest) = rest.split_at_mut(nn);
            let (csum, fz) = rest.split_at_mut(nn);
            // the sums in local arrays (see `dense::accumulate`) when they fit
            let mut buf = [[0.0f64; ACC_MAX]; 3];
            let local = nn <= ACC_MAX;
            let [bu, bd, bs] = &mut buf;
            let (fu, fd, sum) = if local {
                (&mut bu[..nn], &mut bd[..nn], &mut bs[..nn])
            } else {
                (&mut *cfu, &mut *cfd, &mut *csum)
            };
            let (gus, gds) = lm.gt[..2 * nn * nn].split_at(nn * nn);
            for (i, (gu, gd)) in gus.chunks_exact(nn).zip(gds.chunks_exact(nn)).enumerate() {
                let (w, c) = (self.c[i] * self.mu[i], self.c[i]);
                let (zu, zd) = (lm.z[i], lm.z[nn + i]);
                for j in 0..nn {
                    fu[j] += w * gu[j];
                    fd[j] += w * gd[j];
                    sum[j] += c * (gu[j] + gd[j]);
                }
                fz[0] += w * zu;
                fz[1] += w * zd;
                fz[2] += c * (zu + zd);
            }
            if local {
                cfu.copy_from_slice(&buf[0][..nn]);
                cfd.copy_from_slice(&buf[1][..nn]);
                csum.copy_from_slice(&buf[2][..nn]);
            }
        }
    }

    /// Mode-0 upward and downward diffuse flux `Σ c_i μ_i I(±μ_i)` and `Σ c_i (I(μ_i) + I(-μ_i))` at
    /// depth `t_from_top` below the top of layer `lc`, from [`column_fluxes`](Self::column_fluxes); `ea`,
    /// `eb` are `e^{-k_j (t-a)}`, `e^{-k_j (b-t)}` and `ebeam` is `e^{-t/μ0}`.
    fn level_fluxes(
        &self,
        lc: usize,
        t_from_top: f64,
        ea: &[f64],
        eb: &[f64],
        ebeam: f64,
    ) -> (f64, f64, f64) {
        with_streams!(self.nn, |nd| self
            .level_fluxes_sized(lc, t_from_top, ea, eb, ebeam, nd))
    }

    #[inline(always)]
    fn level_fluxes_sized<D: Dim>(
        &self,
        lc: usize,
        t_from_top: f64,
        ea: &[f64],
        eb: &[f64],
        ebeam: f64,
        nd: D,
    ) -> (f64, f64, f64) {
        let nn = nd.get();
        let n2 = 2 * nn;
        let stride = 3 * nn + 3;
        let lm = &self.modes[lc];
        let cf = &self.colflux[lc * stride..(lc + 1) * stride];
        let x = &self.x[n2 * lc..n2 * (lc + 1)];
        let mut fup = ebeam * cf[3 * nn];
        let mut fdn = ebeam * cf[3 * nn + 1];
        let mut sum = ebeam * cf[3 * nn + 2];
        let j0 = if lm.conservative {
            // columns 1 and (t - a) ± h
            let (mut w, mut wh, mut c2) = (0.0, 0.0, 0.0);
            for i in 0..nn {
                let wi = self.c[i] * self.mu[i];
                w += wi;
                wh += wi * lm.h[i];
                c2 += 2.0 * self.c[i];
            }
            let (xt, xb) = (x[0], x[nn]);
            fup += xt * w + xb * (t_from_top * w + wh);
            fdn += xt * w + xb * (t_from_top * w - wh);
            sum += (xt + xb * t_from_top) * c2;
            1
        } else {
            0
        };
        for j in j0..nn {
            let (ct, cb) = (x[j] * ea[j], x[nn + j] * eb[j]);
            fup += ct * cf[j] + cb * cf[nn + j];
            fdn += ct * cf[nn + j] + cb * cf[j];
            sum += (ct + cb) * cf[n2 + j];
        }
        (fup, fdn, sum)
    }

    fn fluxes(&mut self, p: &Problem, out: &mut Solution) {
        let nn = self.nn;
        for lu in 0..p.utau.len() {
            let (lc, t) = (self.lev_layer[lu], self.lev_taup[lu]);
            let sx = &self.seg_exp;
            let (fup, fdn, sum) = self.level_fluxes(
                lc,
                (t - self.taucp[lc]).max(0.0),
                &sx.lev_ka[lu * nn..(lu + 1) * nn],
                &sx.lev_kb[lu * nn..(lu + 1) * nn],
                sx.lev_bt[lu],
            );
            let dir_s = p.fbeam * self.seg_exp.lev_bt[lu];
            let rfldir = p.umu0 * p.fbeam * (-p.utau[lu] / p.umu0).exp();
            out.rfldir[lu] = rfldir;
            out.flup[lu] = 2.0 * PI * fup;
            out.rfldn[lu] = 2.0 * PI * fdn + p.umu0 * dir_s - rfldir;
            out.uavg[lu] = (2.0 * PI * sum + dir_s) / (4.0 * PI);
        }
    }

    /// Mode-`m` radiance at the user angles and levels by integrating the source function.
    ///
    /// With `reuse_raw` the raw source amplitudes of the previous call (the same mode, another
    /// albedo) are used again.
    fn user_intensities(
        &mut self,
        p: &Problem,
        m: usize,
        umu0: f64,
        albedo: f64,
        out: &mut Solution,
        reuse_raw: bool,
    ) {
        with_streams!(self.nn, |nd| self
            .user_intensities_sized(p, m, umu0, albedo, out, reuse_raw, nd))
    }

    #[inline(always)]
    fn user_intensities_sized<D: Dim>(
        &mut self,
        p: &Problem,
        m: usize,
        umu0: f64,
        albedo: f64,
        out: &mut Solution,
        reuse_raw: bool,
        nd: D,
    ) {
        let (nn, nstr) = (nd.get(), p.nstr);
        let n2 = 2 * nn;
        let nl = p.layers.len();
        let m0 = m == 0;
        // the TMS weights of `corrections(p, None)` (same condition as there)
        let fold = p.mode != OutputMode::Full && p.fbeam > 0.0 && !self.no_intensity_correction;
        // Ground-leaving and sky radiance of the mode (isotropic, so only m = 0).
        let mut ibot = 0.0;
        if m0 && albedo > 0.0 {
            let lb = nl - 1;
            let sx = &self.seg_exp;
            let ones = &self.ones[..nn];
            let (_, f, _) = self.level_fluxes(
                lb,
                self.taucp[nl] - self.taucp[lb],
                &sx.lay_k[lb * nn..(lb + 1) * nn],
                ones,
                sx.lay_b0[nl],
            );
            ibot = albedo * (2.0 * f + umu0 * p.fbeam / PI * self.seg_exp.lay_b0[nl]);
        }
        let itop = if m0 { p.fisot } else { 0.0 };
        let fac = p.fbeam / (4.0 * PI) * if m0 { 1.0 } else { 2.0 };
        let na = n2 + 3; // amplitudes per layer: nn top, nn bottom, beam, const(h), spare
        let rs = 2 * n2 + 2; // raw amplitudes per direction and layer (see below)
        if !reuse_raw {
            self.amp_raw.resize(p.umu.len() * nl * rs, 0.0);
        }
        let ncols = out
            .uu
            .first()
            .and_then(|r| r.first())
            .map_or(0, |c| c.len());
        for iu in 0..p.umu.len() {
            let umu = p.umu[iu];
            let lu_ = &self.lam_u[iu * nstr..(iu + 1) * nstr];
            // Source amplitudes per layer. With `w_l = ½ ω'(2l+1)χ'_l Λ_l(μ_u)` and the parity-split
            // sums `y±_i = Σ_l w_l (±1)^{l+m} Λ_l(μ_i)`, the source of column `G⁺_j` is
            // `Σ_i c_i (G⁺_j(μ_i) y⁺_i + G⁺_j(-μ_i) y⁻_i)` (hemispheres swapped for the `-k_j` column).
            // Raw amplitudes (before the column amplitudes `x`) at `amp_raw[(iu nl + lc) rs..]`: `2nn`
            // column sources, the `2nn` projections `y`, the beam source and the conservative `h`
            // part. They depend neither on the ground nor on `x`, so the solves of further albedos
            // (`reuse_raw`) take them as they are; and a direction `-μ` after `μ` takes them from `μ`:
            // `Λ_l(-μ) = (-1)^{l+m} Λ_l(μ)` swaps `y⁺` and `y⁻`, hence the two column sources (the
            // same sums, the same numbers); only the beam source is summed anew.
            let mirror = if reuse_raw {
                None
            } else {
                (0..iu).find(|&i| p.umu[i] == -umu)
            };
            self.amp.clear();
            self.amp.resize(na * nl, 0.0);
            for lc in 0..nl {
                let lm = &self.modes[lc];
                let ab = na * lc;
                let ro = (iu * nl + lc) * rs;
                if !reuse_raw {
                    let (done, cur) = self.amp_raw.split_at_mut(ro);
                    let (raw, rest) = cur[..rs].split_at_mut(n2);
                    let (y, tail) = rest.split_at_mut(n2);
                    let nh = self.nh;
                    let [ne, no] = lm.nterms;
                    if let Some(im) = mirror {
                        let src = &done[(im * nl + lc) * rs..(im * nl + lc + 1) * rs];
                        raw[..nn].copy_from_slice(&src[nn..n2]);
                        raw[nn..].copy_from_slice(&src[..nn]);
                        y[..nn].copy_from_slice(&src[n2 + nn..2 * n2]);
                        y[nn..].copy_from_slice(&src[n2..n2 + nn]);
                    } else {
                        let (ue, uo) = (
                            &self.lam_u_par[2 * iu * nh..2 * iu * nh + ne],
                            &self.lam_u_par[(2 * iu + 1) * nh..(2 * iu + 1) * nh + no],
                        );
                        for i in 0..nn {
                            let even = dot(&lm.ya[2 * i * nh..2 * i * nh + ne], ue);
                            let odd = dot(&lm.ya[(2 * i + 1) * nh..(2 * i + 1) * nh + no], uo);
                            // weights c_i folded in
                            y[i] = 0.5 * self.c[i] * (even + odd);
                            y[nn + i] = 0.5 * self.c[i] * (even - odd);
                        }
                        let (yp, ym) = y.split_at(nn);
                        // the sums in a local array (registers), not in the Vec (see `accumulate`)
                        let mut buf = [0.0f64; 2 * ACC_MAX];
                        let acc = if n2 <= buf.len() {
                            &mut buf[..n2]
                        } else {
                            raw.fill(0.0);
                            &mut *raw
                        };
                        let (at, abt) = acc.split_at_mut(nn);
                        for i in 0..nn {
                            let (gu, gd) = (
                                &lm.gt[i * nn..(i + 1) * nn],
                                &lm.gt[(nn + i) * nn..(nn + i + 1) * nn],
                            );
                            for j in 0..nn {
                                at[j] += gu[j] * yp[i] + gd[j] * ym[i];
                                abt[j] += gu[j] * ym[i] + gd[j] * yp[i];
                            }
                        }
                        if n2 <= buf.len() {
                            raw.copy_from_slice(&buf[..n2]);
                        }
                    }
                    let lg = m + ne.max(no) * 2;
                    let xs = if lg > m {
                        let r = m..lg.min(nstr);
                        dot3(&lm.gl[r.clone()], &lu_[r.clone()], &self.lam0[r])
                    } else {
                        0.0
                    };
                    let (yp, ym) = y.split_at(nn);
                    let (zu, zd) = lm.z.split_at(nn);
                    let sz: f64 = (0..nn).map(|i| zu[i] * yp[i] + zd[i] * ym[i]).sum();
                    tail[0] = sz + fac * xs;
                    if m0 && fold {
                        tail[0] += fac * self.tms_w[iu * nl + lc];
                    }
                    // conservative: bottom column 0 is (t - a)·1 + h; the "1" part gets the amplitude
                    // of top column 0, the "h" part is `gh`.
                    tail[1] = if lm.conservative {
                        (0..nn).map(|i| lm.h[i] * (yp[i] - ym[i])).sum()
                    } else {
                        0.0
                    };
                }
                let cur = &self.amp_raw[ro..ro + rs];
                let xl = &self.x[n2 * lc..n2 * (lc + 1)];
                for ((a, r), x) in self.amp[ab..ab + n2].iter_mut().zip(&cur[..n2]).zip(xl) {
                    *a = r * x;
                }
                self.amp[ab + n2] = cur[2 * n2];
                if lm.conservative {
                    self.amp[ab + n2 + 1] = cur[2 * n2 + 1] * xl[nn];
                }
            }
            // boundary radiance entering each layer along the direction
            self.below.clear();
            self.below.resize(nl, 0.0);
            let whole = |s: &'_ Self, lc: usize| {
                let dl = s.taucp[lc + 1] - s.taucp[lc];
                let seg = Segment {
                    dl,
                    t_from_top: if umu > 0.0 { 0.0 } else { dl },
                    e_dl: &s.seg_exp.lay_k[lc * nn..(lc + 1) * nn],
                    e_far: None,
                    beam_s: s.seg_exp.lay_b0[lc],
                    beam_dl: s.seg_exp.lay_bd[lc],
                };
                segment_source(&s.layer_source(lc, na, umu0), &seg, umu)
            };
            // (whole-layer integrals kept for the levels at the far boundary of a layer)
            self.whole.clear();
            self.whole.resize(nl, (0.0, 1.0));
            if umu > 0.0 {
                let mut v = ibot;
                for lc in (0..nl).rev() {
                    self.below[lc] = v;
                    let (add, tr) = whole(self, lc);
                    self.whole[lc] = (add, tr);
                    v = v * tr + add;
                }
            } else {
                let mut v = itop;
                for lc in 0..nl {
                    self.below[lc] = v;
                    let (add, tr) = whole(self, lc);
                    self.whole[lc] = (add, tr);
                    v = v * tr + add;
                }
            }
            for lu in 0..p.utau.len() {
                let (lc, t) = (self.lev_layer[lu], self.lev_taup[lu]);
                let (a, b) = (self.taucp[lc], self.taucp[lc + 1]);
                let sx = &self.seg_exp;
                let (ea, eb) = (
                    &sx.lev_ka[lu * nn..(lu + 1) * nn],
                    &sx.lev_kb[lu * nn..(lu + 1) * nn],
                );
                let seg = if umu > 0.0 {
                    Segment {
                        dl: b - t,
                        t_from_top: t - a,
                        e_dl: eb,
                        e_far: Some(ea),
                        beam_s: sx.lev_bt[lu],
                        beam_dl: sx.lev_bu[lu],
                    }
                } else {
                    Segment {
                        dl: t - a,
                        t_from_top: t - a,
                        e_dl: ea,
                        e_far: Some(eb),
                        beam_s: sx.lay_b0[lc],
                        beam_dl: sx.lev_bd[lu],
                    }
                };
                // the segment is the whole layer (same exponentials, same result) at its top for
                // upward and at its bottom for downward directions
                let (add, tr) = if (umu > 0.0 && t == a) || (umu < 0.0 && t == b) {
                    self.whole[lc]
                } else {
                    segment_source(&self.layer_source(lc, na, umu0), &seg, umu)
                };
                let val = self.below[lc] * tr + add;
                let row = &mut out.uu[iu][lu];
                if p.mode == OutputMode::Full {
                    for (jp, &phi) in p.phi_deg.iter().enumerate() {
                        row[jp] += val * (m as f64 * (phi - p.phi0_deg).to_radians()).cos();
                    }
                } else {
                    for v in row.iter_mut().take(ncols) {
                        *v += val;
                    }
                }
            }
        }
    }

    /// Source amplitudes of layer `lc` for the current user direction (`na` amplitudes per layer).
    fn layer_source(&self, lc: usize, na: usize, umu0: f64) -> LayerSource<'_> {
        let nn = self.nn;
        let lm = &self.modes[lc];
        let ab = na * lc;
        LayerSource {
            k: &lm.k,
            top: &self.amp[ab..ab + nn],
            bot: &self.amp[ab + nn..ab + 2 * nn],
            beam: self.amp[ab + 2 * nn],
            mu0: umu0,
            conservative: lm.conservative.then(|| self.amp[ab + 2 * nn + 1]),
        }
    }

    /// Exponentials of the integration segments of the current mode, shared by every user direction.
    /// A level at a layer boundary (the usual case) takes them from the whole-layer values — the same
    /// arguments, so the same numbers — instead of calling `exp` again.
    fn segment_exponentials(&mut self, p: &Problem, umu0: f64) {
        let nn = self.nn;
        let nl = p.layers.len();
        let sx = &mut self.seg_exp;
        sx.lay_k.clear();
        sx.lay_b0.clear();
        sx.lay_bd.clear();
        for lc in 0..nl {
            let (a, b) = (self.taucp[lc], self.taucp[lc + 1]);
            sx.lay_k
                .extend(self.modes[lc].k.iter().map(|k| (-k * (b - a)).exp()));
            sx.lay_b0.push((-a / umu0).exp());
            sx.lay_bd.push((-(b - a) / umu0).exp());
        }
        // the beam at the ground
        sx.lay_b0.push((-self.taucp[nl] / umu0).exp());
        sx.lev_ka.clear();
        sx.lev_kb.clear();
        sx.lev_bt.clear();
        sx.lev_bu.clear();
        sx.lev_bd.clear();
        for lu in 0..p.utau.len() {
            let (lc, t) = (self.lev_layer[lu], self.lev_taup[lu]);
            let (a, b) = (self.taucp[lc], self.taucp[lc + 1]);
            let lay = lc * nn..(lc + 1) * nn;
            if t == a {
                sx.lev_ka.extend(std::iter::repeat_n(1.0, nn));
                sx.lev_kb.extend_from_slice(&sx.lay_k[lay]);
                sx.lev_bt.push(sx.lay_b0[lc]);
                sx.lev_bu.push(sx.lay_bd[lc]);
                sx.lev_bd.push(1.0);
            } else if t == b {
                sx.lev_ka.extend_from_slice(&sx.lay_k[lay]);
                sx.lev_kb.extend(std::iter::repeat_n(1.0, nn));
                sx.lev_bt.push(sx.lay_b0[lc + 1]);
                sx.lev_bu.push(1.0);
                sx.lev_bd.push(sx.lay_bd[lc]);
            } else {
                let k = &self.modes[lc].k[..nn];
                sx.lev_ka.extend(k.iter().map(|k| (-k * (t - a)).exp()));
                sx.lev_kb.extend(k.iter().map(|k| (-k * (b - t)).exp()));
                sx.lev_bt.push((-t / umu0).exp());
                sx.lev_bu.push((-(b - t) / umu0).exp());
                sx.lev_bd.push((-(t - a) / umu0).exp());
            }
        }
    }

    /// TMS and IMS corrections of the radiance (with the true `μ0`).
    ///
    /// The TMS weight of a layer needs its phase function at one scattering angle per user direction
    /// (its azimuthal average off the nadir/zenith in the azimuth-averaged mode): the closed form where
    /// the layer has one ([`ScaledLayer::exact_phase`]), else one Legendre series, as long as the
    /// longest moment series that is summed (at least `nstr`, for the delta-M part), and `nmom` long
    /// only where the IMS needs it. Zenith and nadir share one series: `P_k(-x) = (-1)^k P_k(x)`.
    ///
    /// Without the azimuth dependence (not [`OutputMode::Full`]) the TMS single-scattering term has the
    /// form of the beam source, so it is folded into the mode-0 beam amplitude of
    /// [`user_intensities`](Self::user_intensities): with `out == None` this only computes the weights
    /// into `tms_w`, and with `out` it then adds just the IMS.
    fn corrections(&mut self, p: &Problem, mut out: Option<&mut Solution>) {
        let nl = p.layers.len();
        let nstr = p.nstr;
        let umu0 = p.umu0;
        let fac = p.fbeam / (4.0 * PI);
        let theta0 = (-umu0).acos().to_degrees();
        let full = p.mode == OutputMode::Full;
        let ncols = out
            .as_ref()
            .and_then(|o| o.uu.first())
            .and_then(|r| r.first())
            .map_or(1, |c| c.len());
        let folded = !full;
        let weights_only = out.is_none();
        if weights_only {
            self.tms_w.clear();
            self.tms_w.resize(p.umu.len() * nl, 0.0);
        }
        let aureole_at = |umu: f64| {
            umu < 0.0
                && (theta0 - umu.acos().to_degrees()).abs() <= AUREOLE_DEG
                && (full || umu.abs() == 1.0)
        };
        // azimuthal averages off the nadir/zenith and the IMS sum every moment
        let averaged = !full && p.umu.iter().any(|u| u.abs() != 1.0);
        let any_aureole = p.umu.iter().any(|&u| aureole_at(u));
        if folded && !weights_only && !any_aureole {
            // the TMS is in the mode-0 beam source already and no IMS is due
            return;
        }
        for sl in self.layers.iter_mut() {
            if averaged || any_aureole || !sl.has_closed_form() {
                sl.ensure_moments();
            }
        }
        let n_all = self
            .layers
            .iter()
            .map(|l| l.chi.len())
            .max()
            .unwrap_or(1)
            .max(nstr);
        let n_tms = self
            .layers
            .iter()
            .map(|l| if l.has_closed_form() { 0 } else { l.wchi.len() })
            .max()
            .unwrap_or(0)
            .max(nstr);
        self.legendre.ensure(n_all);
        self.pl.resize(n_all, 0.0);
        self.phasa.resize(nl, 0.0);
        let mut pl_mu = std::mem::take(&mut self.pl_mu);
        let mut pl_mu0 = std::mem::take(&mut self.pl_mu0);
        if averaged {
            pl_mu.resize(n_all, 0.0);
            pl_mu0.resize(n_all, 0.0);
            self.legendre.series(-umu0, &mut pl_mu0);
        }
        // `pl[..pl_n]` holds `P_k(pl_x)`
        let (mut pl_x, mut pl_n) = (f64::NAN, 0usize);
        // without azimuth dependence every phi column gets the same correction
        let ncomp = if full { ncols } else { ncols.min(1) };
        for (iu, &umu) in p.umu.iter().enumerate() {
            // the phase function at one scattering angle (else its azimuthal average)
            let at_angle = full || umu.abs() == 1.0;
            let aureole = aureole_at(umu);
            if folded && !weights_only && !aureole {
                continue;
            }
            if !at_angle {
                self.legendre.series(umu, &mut pl_mu);
            }
            let n = if aureole || !at_angle { n_all } else { n_tms };
            for jp in 0..ncomp {
                let ctheta = if full {
                    let dphi = (p.phi_deg[jp] - p.phi0_deg).to_radians();
                    -umu0 * umu
                        + ((1.0 - umu0 * umu0) * (1.0 - umu * umu)).max(0.0).sqrt() * dphi.cos()
                } else {
                    -umu0 * umu
                };
                if !at_angle {
                    for ((o, a), b) in self.pl.iter_mut().zip(&pl_mu).zip(&pl_mu0) {
                        *o = a * b;
                    }
                    pl_n = 0;
                } else if pl_n >= n && pl_x == -ctheta {
                    for v in self.pl[..pl_n].iter_mut().skip(1).step_by(2) {
                        *v = -*v;
                    }
                    pl_x = ctheta;
                } else if !(pl_n >= n && pl_x == ctheta) {
                    self.legendre.series(ctheta, &mut self.pl[..n]);
                    (pl_x, pl_n) = (ctheta, n);
                }
                for (lc, sl) in self.layers.iter().enumerate() {
                    let pa = match sl.exact_phase(ctheta) {
                        Some(v) if at_angle => v,
                        _ => dot(&sl.wchi, &self.pl),
                    };
                    let pm = dot(&sl.wchi_s, &self.pl);
                    // TMS (STWL eq. 68): exact single scattering minus its delta-M counterpart
                    self.phasa[lc] = sl.ssa * pa / (1.0 - sl.f * sl.ssa) - sl.ssa_s * pm;
                }
                let Some(out) = out.as_deref_mut() else {
                    self.tms_w[iu * nl..(iu + 1) * nl].copy_from_slice(&self.phasa);
                    continue;
                };
                for lu in 0..p.utau.len() {
                    let (q, t) = (self.lev_layer[lu], self.lev_taup[lu]);
                    let mut d = if folded {
                        0.0
                    } else {
                        correction::single_scatter(&self.phasa, &self.taucp, q, t, umu, umu0)
                    };
                    if aureole {
                        d -= correction::ims(
                            &self.layers,
                            &self.tauc,
                            q,
                            p.utau[lu],
                            -umu,
                            umu0,
                            nstr,
                            &self.pl,
                        );
                    }
                    if full {
                        out.uu[iu][lu][jp] += fac * d;
                    } else {
                        for v in out.uu[iu][lu].iter_mut() {
                            *v += fac * d;
                        }
                    }
                }
            }
        }
        self.pl_mu = pl_mu;
        self.pl_mu0 = pl_mu0;
    }
}

/// `Σ a_i b_i c_i`.
#[inline]
fn dot3(a: &[f64], b: &[f64], c: &[f64]) -> f64 {
    a.iter().zip(b).zip(c).map(|((x, y), z)| x * y * z).sum()
}

/// Per layer: `e^{-k_j Δ}`, `e^{-a/μ0}`, `e^{-Δ/μ0}`; per output level `t` in `[a, b]`:
/// `e^{-k_j (t-a)}`, `e^{-k_j (b-t)}`, `e^{-t/μ0}`, `e^{-(b-t)/μ0}`, `e^{-(t-a)/μ0}`.
#[derive(Debug, Default)]
struct SegmentExps {
    lay_k: Vec<f64>,
    lay_b0: Vec<f64>,
    lay_bd: Vec<f64>,
    lev_ka: Vec<f64>,
    lev_kb: Vec<f64>,
    lev_bt: Vec<f64>,
    lev_bu: Vec<f64>,
    lev_bd: Vec<f64>,
}

fn reset(v: &mut Vec<f64>, n: usize) {
    v.clear();
    v.resize(n, 0.0);
}
