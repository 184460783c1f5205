//! The assembled scene: geometry and BVH, materials, emitters and the ground → sensor atmosphere, all as
//! plain per-band arrays handed in by the caller.
use crate::RenderError;
use crate::accel::Accel;
use crate::atmosphere::PathAtmosphere;
use crate::mesh::{HeightField, Mesh};
use crate::sky::{SkyDome, Sun};
use crate::surface::Surfaces;
use crate::volume::{Slab, SlabInput};

/// Everything needed to build a [`Scene`].
#[derive(Debug, Clone)]
pub struct SceneInput {
    /// Number of bands of every spectrum.
    pub bands: usize,
    /// The terrain heights (also used for the TIAEM range when the terrain is rendered flat).
    pub dem: HeightField,
    /// Render the terrain as a flat plane at the DEM's mean height.
    pub flat_terrain: bool,
    /// Extra meshes: x/y in the scene frame (centred on the DEM), z in metres above the datum.
    pub extra_meshes: Vec<Mesh>,
    pub surfaces: Surfaces,
    pub sun_zenith_deg: f64,
    /// Clockwise from north.
    pub sun_azimuth_deg: f64,
    /// Beam irradiance at the ground on a plane normal to the sun, per band (= E_dir,horizontal / μs).
    pub sun_irradiance_normal: Vec<f64>,
    /// Black-ground sky radiance; `None` gives an isotropic sky.
    pub sky: Option<SkyDome>,
    /// Rescale the dome per band so its horizontal irradiance equals the diffuse irradiance
    /// Eg(0) − E_dir (keeps the dome consistent with eq. 11).
    pub normalise_sky: bool,
    pub atmosphere: PathAtmosphere,
    /// Sensor altitude above the datum, m.
    pub sensor_altitude_m: f64,
    /// Scattering air column between ground and sensor for the `volumetric` mode.
    pub slab: Option<SlabInput>,
}

/// A scene ready to render.
pub struct Scene {
    pub bands: usize,
    pub accel: Accel,
    pub surfaces: Surfaces,
    pub sun: Sun,
    pub sky: SkyDome,
    pub atmosphere: PathAtmosphere,
    pub slab: Option<Slab>,
    pub dem: HeightField,
    /// Datum height of the scene frame's z = 0 (the DEM minimum), m.
    pub z0_m: f64,
    /// Mean terrain height in the scene frame (the camera's focus plane), m.
    pub focus_z: f64,
    pub sensor_altitude_m: f64,
    /// Scene-average albedo ρ̄ per band.
    pub mean_albedo: Vec<f64>,
    /// Radiance of the ground beyond the scene (flat, albedo ρ̄): ρ̄ Eg(0)/(π(1 − sρ̄)).
    pub outside_radiance: Vec<f64>,
    /// Per-band factors applied to the sky dome by `normalise_sky` (1 when not normalised).
    pub sky_scale: Vec<f64>,
}

impl Scene {
    /// Validate the inputs, build the BVH and the emitters.
    pub fn build(input: SceneInput) -> Result<Self, RenderError> {
        let nb = input.bands;
        if nb == 0 {
            return Err(RenderError::invalid("bands", "at least one band needed"));
        }
        input.dem.validate()?;
        input.surfaces.validate()?;
        input.atmosphere.validate(nb)?;
        if input.surfaces.bands != nb || input.sun_irradiance_normal.len() != nb {
            return Err(RenderError::invalid(
                "bands",
                "materials, sun and atmosphere must have the same band count",
            ));
        }
        let z0 = input.dem.min_height_m();
        let mean_h = input.dem.heights_m.iter().sum::<f64>() / input.dem.heights_m.len() as f64;
        if !(input.sensor_altitude_m > input.dem.heights_m.iter().copied().fold(f64::MIN, f64::max))
        {
            return Err(RenderError::invalid(
                "sensor_altitude_m",
                format!(
                    "{} must be above the highest terrain",
                    input.sensor_altitude_m
                ),
            ));
        }
        let mut mesh = if input.flat_terrain {
            Mesh::flat_terrain(&input.dem, mean_h - z0)
        } else {
            Mesh::terrain(&input.dem, z0)
        };
        for m in &input.extra_meshes {
            m.validate()?;
            let mut shifted = m.clone();
            for p in &mut shifted.positions {
                p.z -= z0 as f32;
            }
            if let Some(&crate::mesh::SurfaceKind::Material(id)) =
                m.kinds.iter().find(|k| match k {
                    crate::mesh::SurfaceKind::Material(id) => {
                        *id as usize >= input.surfaces.materials.len()
                    }
                    _ => false,
                })
            {
                return Err(RenderError::invalid(
                    "mesh material",
                    format!("id {id} not in the library"),
                ));
            }
            mesh.append(&shifted);
        }
        mesh.validate()?;
        let accel = Accel::build_for_rendering(&mesh);
        let sun = Sun::new(
            input.sun_zenith_deg,
            input.sun_azimuth_deg,
            input.sun_irradiance_normal.clone(),
        )?;
        let atm = input.atmosphere;
        let mu_s = input.sun_zenith_deg.to_radians().cos();
        let e_dif: Vec<f64> = (0..nb)
            .map(|b| (atm.e_global_black[b] - input.sun_irradiance_normal[b] * mu_s).max(0.0))
            .collect();
        let (mut sky, sky_scale) = match input.sky {
            Some(mut d) => {
                if d.bands() != nb {
                    return Err(RenderError::invalid(
                        "sky",
                        format!("{} bands, scene has {nb}", d.bands()),
                    ));
                }
                let k = if input.normalise_sky {
                    d.normalise_to(&e_dif)
                } else {
                    vec![1.0; nb]
                };
                (d, k)
            }
            None => {
                let l: Vec<f64> = e_dif.iter().map(|e| e / std::f64::consts::PI).collect();
                (SkyDome::isotropic(&l)?, vec![1.0; nb])
            }
        };
        let mean_albedo = input.surfaces.mean_albedo();
        let backscatter: Vec<f64> = (0..nb)
            .map(|b| atm.backscattered_sky_radiance(b, mean_albedo[b]))
            .collect();
        sky.add_isotropic(&backscatter);
        let outside_radiance = (0..nb)
            .map(|b| atm.flat_ground_radiance(b, mean_albedo[b], mean_albedo[b]))
            .collect();
        let top_z = input.sensor_altitude_m - z0;
        let slab = input
            .slab
            .map(|s| Slab::new(s, top_z, nb, &mean_albedo, &atm.spherical_albedo))
            .transpose()?;
        Ok(Self {
            bands: nb,
            accel,
            surfaces: input.surfaces,
            sun,
            sky,
            atmosphere: atm,
            slab,
            dem: input.dem,
            z0_m: z0,
            focus_z: mean_h - z0,
            sensor_altitude_m: input.sensor_altitude_m,
            mean_albedo,
            outside_radiance,
            sky_scale,
        })
    }

    /// Height of the sensor in the scene frame, m.
    pub fn sensor_z(&self) -> f64 {
        self.sensor_altitude_m - self.z0_m
    }
}
