//! Poses as plain data (`xyz` + `rpy` or a quaternion), and numbers written as expressions
//! (`"1/19"`, `"3pi/2"`) in data files.

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};
use serde::{Deserialize, Deserializer, Serialize};

use dynaplan_robot::{Result, RobotError};

/// A rigid pose: a translation and a rotation given as roll–pitch–yaw (URDF convention:
/// `R = Rz(yaw) · Ry(pitch) · Rx(roll)`) or as a unit quaternion `[x, y, z, w]`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoseSpec {
    /// Translation in metres.
    #[serde(default, deserialize_with = "de_scalar_array")]
    pub xyz: [f64; 3],
    /// Roll, pitch, yaw in radians (ignored when `quat_xyzw` is given).
    #[serde(default, deserialize_with = "de_scalar_array")]
    pub rpy: [f64; 3],
    /// Rotation as a quaternion `[x, y, z, w]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub quat_xyzw: Option<[f64; 4]>,
}

impl PoseSpec {
    /// A pose from a translation and roll–pitch–yaw.
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Self {
        Self {
            xyz,
            rpy,
            quat_xyzw: None,
        }
    }

    /// The plain-data form of an isometry (as a quaternion, which is exact).
    pub fn from_isometry(iso: &Isometry3<f64>) -> Self {
        let q = iso.rotation.quaternion();
        let t = iso.translation.vector;
        Self {
            xyz: [t.x, t.y, t.z],
            rpy: [0.0; 3],
            quat_xyzw: Some([q.i, q.j, q.k, q.w]),
        }
    }

    /// The isometry, or an error when a value is not finite or the quaternion is zero.
    pub fn to_isometry(&self) -> Result<Isometry3<f64>> {
        let finite = self.xyz.iter().chain(&self.rpy).all(|v| v.is_finite());
        if !finite {
            return Err(RobotError::spec("pose", "a value is not a finite number"));
        }
        let rotation = match self.quat_xyzw {
            Some(q) => quaternion(q)?,
            None => UnitQuaternion::from_euler_angles(self.rpy[0], self.rpy[1], self.rpy[2]),
        };
        Ok(Isometry3::from_parts(
            Translation3::new(self.xyz[0], self.xyz[1], self.xyz[2]),
            rotation,
        ))
    }
}

fn quaternion([x, y, z, w]: [f64; 4]) -> Result<UnitQuaternion<f64>> {
    let q = Quaternion::new(w, x, y, z);
    if !q.coords.iter().all(|v| v.is_finite()) || q.norm() < 1e-9 {
        return Err(RobotError::spec(
            "pose",
            "quaternion must be finite and non-zero",
        ));
    }
    Ok(UnitQuaternion::from_quaternion(q))
}

/// Parses a number written as a float or a simple expression: `0.5`, `1/19`, `39/19`, `pi`,
/// `-pi/2`, `3pi/2`, `2*pi`.
pub fn parse_scalar(text: &str) -> Result<f64> {
    let bad = || RobotError::spec("number", format!("`{text}` is not a number or a fraction"));
    let s: String = text.chars().filter(|c| !c.is_whitespace()).collect();
    let s = s.to_ascii_lowercase();
    let (num, den) = match s.split_once('/') {
        Some((n, d)) => (n.to_string(), Some(d.to_string())),
        None => (s.clone(), None),
    };
    let term = |t: &str| -> Option<f64> {
        if let Some(coef) = t.strip_suffix("pi") {
            let coef = coef.strip_suffix('*').unwrap_or(coef);
            let c = match coef {
                "" | "+" => 1.0,
                "-" => -1.0,
                c => c.parse::<f64>().ok()?,
            };
            Some(c * std::f64::consts::PI)
        } else {
            t.parse::<f64>().ok()
        }
    };
    let n = term(&num).ok_or_else(bad)?;
    let v = match den {
        Some(d) => {
            let d = term(&d).ok_or_else(bad)?;
            if d == 0.0 {
                return Err(bad());
            }
            n / d
        }
        None => n,
    };
    if v.is_finite() { Ok(v) } else { Err(bad()) }
}

/// A number in a data file: a float or an expression string (see [`parse_scalar`]).
#[derive(Deserialize)]
#[serde(untagged)]
enum ScalarRepr {
    Number(f64),
    Text(String),
}

impl ScalarRepr {
    fn value<E: serde::de::Error>(self) -> std::result::Result<f64, E> {
        match self {
            ScalarRepr::Number(v) => Ok(v),
            ScalarRepr::Text(s) => parse_scalar(&s).map_err(E::custom),
        }
    }
}

/// serde: deserialises a number written as a float or an expression string.
pub fn de_scalar<'de, D: Deserializer<'de>>(d: D) -> std::result::Result<f64, D::Error> {
    ScalarRepr::deserialize(d)?.value()
}

/// serde: deserialises an array of numbers, each a float or an expression string.
pub fn de_scalar_array<'de, D: Deserializer<'de>, const N: usize>(
    d: D,
) -> std::result::Result<[f64; N], D::Error> {
    let v: Vec<ScalarRepr> = Vec::deserialize(d)?;
    if v.len() != N {
        return Err(serde::de::Error::custom(format!(
            "expected {N} numbers, got {}",
            v.len()
        )));
    }
    let mut out = [0.0; N];
    for (o, x) in out.iter_mut().zip(v) {
        *o = x.value()?;
    }
    Ok(out)
}
