//! Keyframe animation as glTF 2.0 defines it: per-node translation, rotation and scale
//! channels with step, linear (slerp for rotations) or cubic-spline interpolation.

use glam::{Mat4, Quat, Vec3, Vec4};

/// A node's local transform, `T * R * S`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trs {
    pub translation: Vec3,
    pub rotation: Quat,
    pub scale: Vec3,
}

impl Trs {
    /// The identity transform.
    pub const IDENTITY: Self = Self { translation: Vec3::ZERO, rotation: Quat::IDENTITY, scale: Vec3::ONE };

    /// `parent_from_local` as a matrix.
    #[must_use]
    pub fn matrix(&self) -> Mat4 {
        Mat4::from_scale_rotation_translation(self.scale, self.rotation, self.translation)
    }
}

/// Which part of a node's transform a channel drives.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Property {
    Translation,
    Rotation,
    Scale,
}

/// How values between keyframes are found (glTF `sampler.interpolation`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interpolation {
    Step,
    Linear,
    CubicSpline,
}

/// One animated property of one node.
#[derive(Clone, Debug, PartialEq)]
pub struct Channel {
    /// Index into the model's nodes.
    pub node: usize,
    pub property: Property,
    pub interpolation: Interpolation,
    /// Keyframe times, seconds, non-decreasing and finite.
    pub times: Vec<f32>,
    /// One value per key (three per key for cubic splines: in-tangent, value, out-tangent).
    /// Translations and scales use `xyz`; rotations are quaternions `xyzw`.
    pub values: Vec<Vec4>,
}

impl Channel {
    /// The channel's value at clip time `t` (clamped to the first and last keys).
    #[must_use]
    pub fn sample(&self, t: f32) -> Vec4 {
        let n = self.times.len();
        let stride = if self.interpolation == Interpolation::CubicSpline { 3 } else { 1 };
        let value = |k: usize| self.values[k * stride + stride / 2];
        if n == 1 || t <= self.times[0] {
            return value(0);
        }
        if t >= self.times[n - 1] {
            return value(n - 1);
        }
        // Last key at or before t; 0 <= k < n - 1 because times[0] < t < times[n - 1].
        let k = self.times.partition_point(|&tk| tk <= t) - 1;
        let dt = self.times[k + 1] - self.times[k];
        if dt <= 0.0 {
            return value(k + 1);
        }
        let s = (t - self.times[k]) / dt;
        let result = match self.interpolation {
            Interpolation::Step => value(k),
            Interpolation::Linear => {
                if self.property == Property::Rotation {
                    let a = Quat::from_vec4(value(k)).normalize();
                    let b = Quat::from_vec4(value(k + 1)).normalize();
                    return Vec4::from(a.slerp(b, s));
                }
                value(k).lerp(value(k + 1), s)
            }
            Interpolation::CubicSpline => {
                // glTF 2.0 spec, appendix C: Hermite spline with tangents scaled by dt.
                let (s2, s3) = (s * s, s * s * s);
                let out_tangent = self.values[3 * k + 2];
                let in_tangent = self.values[3 * (k + 1)];
                value(k) * (2.0 * s3 - 3.0 * s2 + 1.0)
                    + out_tangent * (dt * (s3 - 2.0 * s2 + s))
                    + value(k + 1) * (-2.0 * s3 + 3.0 * s2)
                    + in_tangent * (dt * (s3 - s2))
            }
        };
        if self.property == Property::Rotation {
            return Vec4::from(Quat::from_vec4(result).normalize());
        }
        result
    }
}

/// A named animation: a set of channels played together.
#[derive(Clone, Debug, PartialEq)]
pub struct Clip {
    pub name: String,
    pub channels: Vec<Channel>,
    /// Earliest keyframe time over all channels, seconds.
    pub start: f32,
    /// Latest keyframe time over all channels, seconds.
    pub end: f32,
}

impl Clip {
    /// Builds a clip, finding its time range from the channels.
    #[must_use]
    pub fn new(name: String, channels: Vec<Channel>) -> Self {
        let start = channels.iter().filter_map(|c| c.times.first()).fold(f32::INFINITY, |a, &b| a.min(b));
        let end = channels.iter().filter_map(|c| c.times.last()).fold(f32::NEG_INFINITY, |a, &b| a.max(b));
        let (start, end) = if start.is_finite() { (start, end) } else { (0.0, 0.0) };
        Self { name, channels, start, end }
    }

    /// Length of one loop, seconds.
    #[must_use]
    pub fn duration(&self) -> f32 {
        self.end - self.start
    }

    /// The clip time that scene time `t` maps to: the clip loops, and `t = 0` is its start.
    #[must_use]
    pub fn looped_time(&self, t: f32) -> f32 {
        let d = self.duration();
        if d > 0.0 && t.is_finite() {
            self.start + t.rem_euclid(d)
        } else {
            self.start
        }
    }

    /// Overwrites the animated properties of `local` with their values at clip time `t`.
    pub fn apply(&self, t: f32, local: &mut [Trs]) {
        for channel in &self.channels {
            let v = channel.sample(t);
            let trs = &mut local[channel.node];
            match channel.property {
                Property::Translation => trs.translation = v.truncate(),
                Property::Rotation => trs.rotation = Quat::from_vec4(v),
                Property::Scale => trs.scale = v.truncate(),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn channel(property: Property, interpolation: Interpolation, times: &[f32], values: &[Vec4]) -> Channel {
        Channel { node: 0, property, interpolation, times: times.to_vec(), values: values.to_vec() }
    }

    #[test]
    fn linear_and_step_translation_match_hand_computed_values() {
        let values = [Vec4::new(0.0, 0.0, 0.0, 0.0), Vec4::new(2.0, 4.0, -6.0, 0.0)];
        let lin = channel(Property::Translation, Interpolation::Linear, &[1.0, 3.0], &values);
        assert_eq!(lin.sample(2.0), Vec4::new(1.0, 2.0, -3.0, 0.0));
        assert_eq!(lin.sample(0.0), values[0], "clamped before the first key");
        assert_eq!(lin.sample(9.0), values[1], "clamped after the last key");
        let step = channel(Property::Translation, Interpolation::Step, &[1.0, 3.0], &values);
        assert_eq!(step.sample(2.9), values[0]);
        assert_eq!(step.sample(3.0), values[1]);
    }

    #[test]
    fn linear_rotation_is_a_slerp() {
        let a = Quat::IDENTITY;
        let b = Quat::from_rotation_y(2.0);
        let c = channel(Property::Rotation, Interpolation::Linear, &[0.0, 1.0], &[a.into(), b.into()]);
        let q = Quat::from_vec4(c.sample(0.25));
        // Slerp moves at constant angular speed: a quarter of the way is 0.5 rad.
        assert!(q.angle_between(Quat::from_rotation_y(0.5)) < 1e-5);
    }

    #[test]
    fn cubic_spline_reproduces_a_cubic_polynomial() {
        // x(t) = t^3 on keys 0, 1, 2: values and derivatives 3t^2 as tangents; Hermite
        // interpolation reproduces any cubic exactly (to f32 rounding, 1e-5).
        let keys = [0.0f32, 1.0, 2.0];
        let mut values = Vec::new();
        for &t in &keys {
            let d = Vec4::new(3.0 * t * t, 0.0, 0.0, 0.0);
            values.extend([d, Vec4::new(t * t * t, 0.0, 0.0, 0.0), d]);
        }
        let c = channel(Property::Translation, Interpolation::CubicSpline, &keys, &values);
        for t in [0.3f32, 1.0, 1.5, 1.9] {
            assert!((c.sample(t).x - t * t * t).abs() < 1e-5, "t = {t}");
        }
    }

    #[test]
    fn clips_loop_from_their_start() {
        let c = channel(Property::Translation, Interpolation::Linear, &[0.5, 2.5], &[Vec4::ZERO, Vec4::ONE]);
        let clip = Clip::new("walk".into(), vec![c]);
        assert_eq!(clip.duration(), 2.0);
        assert_eq!(clip.looped_time(0.0), 0.5);
        assert!((clip.looped_time(5.25) - 1.75).abs() < 1e-6);
        assert!((clip.looped_time(-0.5) - 2.0).abs() < 1e-6);
    }
}
