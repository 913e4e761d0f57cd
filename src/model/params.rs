//! The parameter file (a contract: docs/parameters.md) and the validated tire it describes.
//!
//! Every section and key is optional and defaults to the chapter's data set (11.52).
//! Unknown keys are errors, so a typo never falls back silently to a default.

use super::load::{LoadModel, LOAD_DEFAULTS};
use super::Shape;
use crate::error::{Error, Result};
use serde::Deserialize;
use std::path::Path;

/// The data set (11.52) written out as a parameter file; bristle's built-in default.
pub const DEFAULT_PARAMS_TOML: &str = include_str!("default_params.toml");

/// The built-in default with a `[load]` table filled in (`bristle params --load`): the load
/// model of [`LoadModel`], an extension beyond the chapter, with the values of
/// [`LOAD_DEFAULTS`].
pub const DEFAULT_PARAMS_LOAD_TOML: &str = concat!(
    include_str!("default_params.toml"),
    "\n",
    include_str!("load_table.toml")
);

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    patch: Option<RawPatch>,
    pressure: Option<RawPressure>,
    friction: Option<RawFriction>,
    tread: Option<RawTread>,
    carcass: Option<RawCarcass>,
    wheel: Option<RawWheel>,
    load: Option<RawLoad>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLoad {
    na: Option<f64>,
    nb: Option<f64>,
    p_mu: Option<f64>,
    cz: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPatch {
    shape: Option<String>,
    a: Option<f64>,
    b: Option<f64>,
    n: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPressure {
    p0: Option<f64>,
    fz: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFriction {
    mu0: Option<f64>,
    chi: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTread {
    k: Option<f64>,
    kx: Option<f64>,
    ky: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCarcass {
    wx: Option<f64>,
    wy: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawWheel {
    rr: Option<f64>,
    eps_r: Option<f64>,
    c_r: Option<f64>,
}

/// A validated brush-model tire (sect. 11.2: "we assume as given the following parameters").
///
/// Construct with [`Tire::default`] (data set (11.52)), [`Tire::from_toml_str`] or
/// [`Tire::from_file`]; if you build or change one by hand, call [`Tire::validate`].
#[derive(Debug, Clone, PartialEq)]
pub struct Tire {
    /// Contact-patch shape (sect. 11.1.2).
    pub shape: Shape,
    /// Half-length of the patch a, m.
    pub a: f64,
    /// Half-width of the patch b, m.
    pub b: f64,
    /// Peak pressure p0 of the parabolic distribution (11.3), Pa; the same on every line.
    pub p0: f64,
    /// Static friction coefficient μ0 (11.19), dimensionless.
    pub mu0: f64,
    /// χ with μ0 = (1 + χ) μ1 (11.19), dimensionless, ≥ 0.
    pub chi: f64,
    /// Longitudinal bristle stiffness k_xx (11.21), N/m³.
    pub kx: f64,
    /// Lateral bristle stiffness k_yy (11.21), N/m³ (= kx when isotropic (11.20)).
    pub ky: f64,
    /// Longitudinal carcass stiffness w_x (11.14), N/m.
    pub wx: f64,
    /// Lateral carcass stiffness w_y (11.14), N/m.
    pub wy: f64,
    /// Rolling radius r_r (2.68), m.
    pub rr: f64,
    /// Camber reduction factor ε_r (2.68), dimensionless, in [0, 1).
    pub eps_r: f64,
    /// Lateral offset c_r(γ) of D from O used in M_z (11.75), m (0 unless given).
    pub c_r: f64,
    /// How the patch, pressure and friction follow the load ([`Tire::at_load`]; an
    /// extension beyond the chapter), where the parameter file has a `[load]` table.
    pub load: Option<LoadModel>,
}

impl Default for Tire {
    /// The data set (11.52).
    fn default() -> Self {
        Tire {
            shape: Shape::Rectangle,
            a: 0.075,
            b: 0.056,
            p0: 3.0e5,
            mu0: 1.0,
            chi: 0.2,
            kx: 3.0e7,
            ky: 3.0e7,
            wx: 5.0e5,
            wy: 1.25e5,
            rr: 0.25,
            eps_r: 0.0,
            c_r: 0.0,
            load: None,
        }
    }
}

/// Range of the peak pressure p0, Pa.
const P0_MIN: f64 = 1.0;
const P0_MAX: f64 = 1e10;

/// `v` within [lo, hi] (finite), else an error naming `key` and the range.
fn within(key: &str, v: f64, lo: f64, hi: f64, allowed: &'static str) -> Result<f64> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(v)
    } else {
        Err(Error::InvalidParameter {
            key: key.to_string(),
            value: v,
            allowed,
        })
    }
}

/// A tread stiffness under the key `key`, in its range [1e3, 1e13] N/m³.
fn tread_k(key: &str, v: f64) -> Result<f64> {
    within(key, v, 1e3, 1e13, "a number in [1e3, 1e13] N/m^3")
}

/// (kx, ky) of the `[tread]` table: `k`, or both `kx` and `ky`, or the default's.
fn tread_stiffness(tread: &RawTread, d: &Tire) -> Result<(f64, f64)> {
    Ok(match (tread.k, tread.kx, tread.ky) {
        (Some(_), Some(_), _) => {
            return Err(Error::Conflict {
                first: "tread.k",
                second: "tread.kx",
            })
        }
        (Some(_), _, Some(_)) => {
            return Err(Error::Conflict {
                first: "tread.k",
                second: "tread.ky",
            })
        }
        // Checked here, where the key the user wrote is known (validate() sees kx = ky
        // and names `tread.k`, but not where k is NaN, which equals nothing).
        (Some(k), None, None) => {
            let k = tread_k("tread.k", k)?;
            (k, k)
        }
        (None, Some(kx), Some(ky)) => (kx, ky),
        (None, Some(_), None) => {
            return Err(Error::Missing {
                key: "tread.ky",
                why: "tread.kx and tread.ky are required together (anisotropic K = diag(kx, ky)); for an isotropic tread give tread.k",
            })
        }
        (None, None, Some(_)) => {
            return Err(Error::Missing {
                key: "tread.kx",
                why: "tread.kx and tread.ky are required together (anisotropic K = diag(kx, ky)); for an isotropic tread give tread.k",
            })
        }
        (None, None, None) => (d.kx, d.ky),
    })
}

/// The load model of a `[load]` table (its keys' defaults: [`LOAD_DEFAULTS`]) for `tire`,
/// whose load is the nominal F_z0.
fn load_model(raw: Option<RawLoad>, tire: &Tire) -> Result<Option<LoadModel>> {
    let Some(l) = raw else {
        return Ok(None);
    };
    let model = LoadModel {
        fz0: tire.fz(),
        na: l.na.unwrap_or(LOAD_DEFAULTS.na),
        nb: l.nb.unwrap_or(LOAD_DEFAULTS.nb),
        p_mu: l.p_mu.unwrap_or(LOAD_DEFAULTS.p_mu),
        cz: l.cz,
    };
    model.validate()?;
    Ok(Some(model))
}

impl Tire {
    /// Kinetic friction coefficient μ1 = μ0 / (1 + χ) (11.19).
    pub fn mu1(&self) -> f64 {
        self.mu0 / (1.0 + self.chi)
    }

    /// Vertical load F_z = (2/3) p0 · area, N ((11.4), (11.6), (11.9)).
    pub fn fz(&self) -> f64 {
        2.0 / 3.0 * self.p0 * self.shape.area(self.a, self.b)
    }

    /// Whether K = k I (11.20), i.e. kx = ky.
    pub fn is_isotropic(&self) -> bool {
        self.kx == self.ky
    }

    /// Reads a parameter file (TOML, docs/parameters.md).
    pub fn from_file(path: &Path) -> Result<Tire> {
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_toml_str(&text, &path.display().to_string())
    }

    /// Parses parameter-file text; `origin` names it in error messages.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Tire> {
        let raw: RawFile = toml::from_str(text).map_err(|e| Error::ParamSyntax {
            path: origin.to_string(),
            message: e.to_string().trim_end().replace('\n', " | "),
        })?;
        let d = Tire::default();
        let patch = raw.patch.unwrap_or_default();
        let shape = match patch.shape.as_deref() {
            None | Some("rectangle") => Shape::Rectangle,
            Some("ellipse") => Shape::Ellipse,
            Some("superellipse") => {
                let n = patch.n.unwrap_or(4.0);
                Shape::Superellipse { n }
            }
            Some(other) => return Err(Error::UnknownShape(other.to_string())),
        };
        if patch.n.is_some() && !matches!(shape, Shape::Superellipse { .. }) {
            return Err(Error::Missing {
                key: "patch.shape = \"superellipse\"",
                why:
                    "patch.n is the exponent of the superellipse and needs shape = \"superellipse\"",
            });
        }
        let a = patch.a.unwrap_or(d.a);
        let b = patch.b.unwrap_or(d.b);
        let friction = raw.friction.unwrap_or_default();
        let tread = raw.tread.unwrap_or_default();
        let (kx, ky) = tread_stiffness(&tread, &d)?;
        let carcass = raw.carcass.unwrap_or_default();
        let wheel = raw.wheel.unwrap_or_default();
        let mut tire = Tire {
            shape,
            a,
            b,
            p0: d.p0,
            mu0: friction.mu0.unwrap_or(d.mu0),
            chi: friction.chi.unwrap_or(d.chi),
            kx,
            ky,
            wx: carcass.wx.unwrap_or(d.wx),
            wy: carcass.wy.unwrap_or(d.wy),
            rr: wheel.rr.unwrap_or(d.rr),
            eps_r: wheel.eps_r.unwrap_or(d.eps_r),
            c_r: wheel.c_r.unwrap_or(d.c_r),
            load: None,
        };
        let pressure = raw.pressure.unwrap_or_default();
        match (pressure.p0, pressure.fz) {
            (Some(_), Some(_)) => {
                return Err(Error::Conflict {
                    first: "pressure.p0",
                    second: "pressure.fz",
                })
            }
            (Some(p0), None) => {
                tire.p0 = within(
                    "pressure.p0",
                    p0,
                    P0_MIN,
                    P0_MAX,
                    "a number in [1, 1e10] Pa",
                )?
            }
            (None, Some(fz)) => {
                let fz = within("pressure.fz", fz, 1e-3, 1e8, "a number in [1e-3, 1e8] N")?;
                // Shape and size first, so that the area is meaningful.
                tire.validate_geometry()?;
                tire.p0 = 1.5 * fz / tire.shape.area(tire.a, tire.b);
                if !(P0_MIN..=P0_MAX).contains(&tire.p0) {
                    return Err(Error::InvalidParameter {
                        key: "pressure.fz".into(),
                        value: fz,
                        allowed: "a load whose peak pressure p0 = 1.5 fz / area is in [1, 1e10] Pa for this patch",
                    });
                }
            }
            (None, None) => {}
        }
        tire.validate()?;
        tire.load = load_model(raw.load, &tire)?;
        Ok(tire)
    }

    fn validate_geometry(&self) -> Result<()> {
        within("patch.a", self.a, 1e-4, 10.0, "a number in [1e-4, 10] m")?;
        within("patch.b", self.b, 1e-4, 10.0, "a number in [1e-4, 10] m")?;
        if let Shape::Superellipse { n } = self.shape {
            if !(n.is_finite() && n > 2.0 && n <= 1000.0) {
                return Err(Error::InvalidParameter {
                    key: "patch.n".into(),
                    value: n,
                    allowed: "a number in (2, 1000]",
                });
            }
        }
        Ok(())
    }

    /// Checks every parameter against its allowed range (docs/parameters.md); the error
    /// names the key. The ranges are wide enough for any tire, from a bicycle to a mining
    /// truck, and narrow enough that no arithmetic of the solvers overflows or underflows.
    pub fn validate(&self) -> Result<()> {
        self.validate_geometry()?;
        within(
            "pressure.p0",
            self.p0,
            P0_MIN,
            P0_MAX,
            "a number in [1, 1e10] Pa",
        )?;
        within(
            "friction.mu0",
            self.mu0,
            1e-3,
            10.0,
            "a number in [1e-3, 10]",
        )?;
        within("friction.chi", self.chi, 0.0, 10.0, "a number in [0, 10]")?;
        if self.is_isotropic() {
            tread_k("tread.k", self.kx)?;
        } else {
            tread_k("tread.kx", self.kx)?;
            tread_k("tread.ky", self.ky)?;
            // Far beyond a factor 2 the direction of the sliding stress turns so stiffly
            // under spin that the anisotropic march costs seconds to minutes per point
            // (measured: 13-30 s at 77 and 471, milliseconds at 30); treads differ by a
            // factor 2 at most.
            within(
                "tread.ky/tread.kx",
                self.ky / self.kx,
                0.05,
                20.0,
                "a stiffness ratio in [0.05, 20]",
            )?;
        }
        const W: &str = "a number in [1e2, 1e12] N/m";
        within("carcass.wx", self.wx, 1e2, 1e12, W)?;
        within("carcass.wy", self.wy, 1e2, 1e12, W)?;
        within("wheel.rr", self.rr, 1e-3, 10.0, "a number in [1e-3, 10] m")?;
        if !(self.eps_r.is_finite() && (0.0..1.0).contains(&self.eps_r)) {
            return Err(Error::InvalidParameter {
                key: "wheel.eps_r".into(),
                value: self.eps_r,
                allowed: "a number in [0, 1)",
            });
        }
        within(
            "wheel.c_r",
            self.c_r,
            -10.0,
            10.0,
            "a number in [-10, 10] m",
        )?;
        if let Some(l) = &self.load {
            l.validate()?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_data_set() {
        let t = Tire::from_toml_str("", "<test>").unwrap();
        assert_eq!(t, Tire::default());
        let t = Tire::from_toml_str(DEFAULT_PARAMS_TOML, "<test>").unwrap();
        assert_eq!(t, Tire::default());
    }

    #[test]
    fn fz_and_p0_roundtrip_each_shape() {
        for shape in ["rectangle", "ellipse", "superellipse"] {
            let t = Tire::from_toml_str(
                &format!("[patch]\nshape = \"{shape}\"\n[pressure]\nfz = 3000.0\n"),
                "<t>",
            )
            .unwrap();
            assert!((t.fz() - 3000.0).abs() < 1e-9, "{shape}");
        }
        // (11.7): p0 = 3/2 Fz / (2a 2b).
        let t = Tire::default();
        assert!((t.fz() - 2.0 / 3.0 * 3.0e5 * 4.0 * 0.075 * 0.056).abs() < 1e-9);
    }

    #[test]
    fn errors_name_the_key() {
        let e = Tire::from_toml_str("[tread]\nk = -1.0\n", "<t>").unwrap_err();
        assert!(e.to_string().contains("tread.k"), "{e}");
        let e = Tire::from_toml_str("[tread]\nkk = 1.0\n", "<t>").unwrap_err();
        assert!(e.to_string().contains("kk"), "{e}");
        let e = Tire::from_toml_str("[friction]\nchi = -0.1\n", "<t>").unwrap_err();
        assert!(e.to_string().contains("friction.chi"), "{e}");
        let e = Tire::from_toml_str("[pressure]\np0 = 1.0\nfz = 2.0\n", "<t>").unwrap_err();
        assert!(e.to_string().contains("pressure.fz"), "{e}");
        let e = Tire::from_toml_str("[patch]\nshape = \"hexagon\"\n", "<t>").unwrap_err();
        assert!(e.to_string().contains("hexagon"), "{e}");
        let e =
            Tire::from_toml_str("[patch]\nshape = \"superellipse\"\nn = 2.0\n", "<t>").unwrap_err();
        assert!(e.to_string().contains("patch.n"), "{e}");
    }

    #[test]
    fn integers_are_accepted_for_floats() {
        let t = Tire::from_toml_str("[tread]\nk = 30000000\n", "<t>").unwrap();
        assert_eq!(t.kx, 3.0e7);
    }
}
