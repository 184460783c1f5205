#!/usr/bin/env bash
# Regenerate the synthetic measured panels of fits/selene with the scenario's forward model (the embedded
# atmosphere model, [forward] model = "embedded") at the paper's searched values (Cw = 0.22 g/m³,
# R = 0.024 km, section 7.1; everything else as in fit.toml):
#   measured_{white,black}.csv              Gaussian noise of SNR 200, seed 1 (what fit.toml / fit_tau.toml fit)
#   noise_free/measured_{white,black}.csv   the same without noise (exact-recovery checks)
set -euo pipefail
cd "$(dirname "$0")/../.."
truth=cloud.liquid_water_g_m3=0.22,cloud.thickness_km=0.024
cargo run --release -q -- fit fits/selene/fit.toml --synthesize "$truth" --snr 200 --seed 1
cargo run --release -q -- fit fits/selene/fit.toml --synthesize "$truth" --out fits/selene/noise_free
