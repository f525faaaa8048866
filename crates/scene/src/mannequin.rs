//! The built-in procedural mannequin: rigid ellipsoid parts (pelvis, torso, neck and head,
//! upper arms, forearms and hands, thighs, shins, feet), each skinned with weight 1 to its
//! own joint of a 13-joint hierarchy, a walk cycle generated in code that follows a circle
//! of radius [`WALK_RADIUS`] around the model origin, and an explicit 16-sphere rig.
//!
//! Model space: metres, +Y up, the character stands at the origin facing +Z in its rest
//! pose, about 1.78 m tall; the clip moves it (node "root") around the circle.

use std::f32::consts::{PI, TAU};

use glam::{Mat4, Quat, Vec3, Vec4};

use crate::animation::{Channel, Clip, Interpolation, Property, Trs};
use crate::asset::{topological_order, Binding, Model, Node, Primitive, Skin};
use crate::proxies::{Rig, RigSphere};
use crate::shapes::append_ellipsoid;

/// Radius of the walked circle, metres.
pub const WALK_RADIUS: f32 = 1.6;
/// Seconds per gait cycle (two steps).
pub const STRIDE_PERIOD: f32 = 1.0;
/// Gait cycles per lap; the clip is one lap.
pub const CYCLES_PER_LAP: usize = 8;
/// Keyframes per second of the generated clip.
const KEY_RATE: f32 = 30.0;

/// Nodes: name, parent, rest translation. Node 0 ("root") carries the path; the others
/// are the skin's joints (joint `j` is node `j + 1`).
const NODES: [(&str, Option<usize>, [f32; 3]); 14] = [
    ("root", None, [0.0, 0.0, 0.0]),
    ("hips", Some(0), [0.0, 0.95, 0.0]),
    ("chest", Some(1), [0.0, 0.22, 0.0]),
    ("head", Some(2), [0.0, 0.36, 0.0]),
    ("upper_arm_L", Some(2), [0.2, 0.28, 0.0]),
    ("forearm_L", Some(4), [0.0, -0.3, 0.0]),
    ("upper_arm_R", Some(2), [-0.2, 0.28, 0.0]),
    ("forearm_R", Some(6), [0.0, -0.3, 0.0]),
    ("thigh_L", Some(1), [0.1, -0.05, 0.0]),
    ("shin_L", Some(8), [0.0, -0.43, 0.0]),
    ("foot_L", Some(9), [0.0, -0.42, 0.0]),
    ("thigh_R", Some(1), [-0.1, -0.05, 0.0]),
    ("shin_R", Some(11), [0.0, -0.43, 0.0]),
    ("foot_R", Some(12), [0.0, -0.42, 0.0]),
];

/// Body parts: node, centre in the node's frame, semi-axes.
const PARTS: [(usize, [f32; 3], [f32; 3]); 18] = [
    (1, [0.0, 0.0, 0.0], [0.16, 0.11, 0.11]),
    (2, [0.0, 0.15, 0.0], [0.18, 0.24, 0.12]),
    (3, [0.0, 0.02, 0.0], [0.05, 0.07, 0.05]),
    (3, [0.0, 0.14, 0.01], [0.095, 0.12, 0.105]),
    (4, [0.0, -0.14, 0.0], [0.05, 0.16, 0.05]),
    (5, [0.0, -0.14, 0.0], [0.045, 0.15, 0.045]),
    (5, [0.0, -0.33, 0.01], [0.035, 0.07, 0.03]),
    (6, [0.0, -0.14, 0.0], [0.05, 0.16, 0.05]),
    (7, [0.0, -0.14, 0.0], [0.045, 0.15, 0.045]),
    (7, [0.0, -0.33, 0.01], [0.035, 0.07, 0.03]),
    (8, [0.0, -0.21, 0.0], [0.075, 0.24, 0.075]),
    (9, [0.0, -0.21, 0.0], [0.055, 0.23, 0.055]),
    (10, [0.0, -0.02, 0.06], [0.05, 0.035, 0.12]),
    (11, [0.0, -0.21, 0.0], [0.075, 0.24, 0.075]),
    (12, [0.0, -0.21, 0.0], [0.055, 0.23, 0.055]),
    (13, [0.0, -0.02, 0.06], [0.05, 0.035, 0.12]),
    // Shoulders: bridge the torso and the upper arms.
    (4, [0.0, -0.01, 0.0], [0.06, 0.06, 0.06]),
    (6, [0.0, -0.01, 0.0], [0.06, 0.06, 0.06]),
];

/// The explicit rig: node name, centre in the node's frame, radius.
const RIG: [(&str, [f32; 3], f32); 16] = [
    ("hips", [0.0, 0.0, 0.0], 0.14),
    ("chest", [0.0, 0.06, 0.0], 0.15),
    ("chest", [0.0, 0.25, 0.0], 0.15),
    ("head", [0.0, 0.13, 0.01], 0.11),
    ("upper_arm_L", [0.0, -0.12, 0.0], 0.06),
    ("forearm_L", [0.0, -0.17, 0.0], 0.055),
    ("upper_arm_R", [0.0, -0.12, 0.0], 0.06),
    ("forearm_R", [0.0, -0.17, 0.0], 0.055),
    ("thigh_L", [0.0, -0.11, 0.0], 0.085),
    ("thigh_L", [0.0, -0.32, 0.0], 0.075),
    ("shin_L", [0.0, -0.2, 0.0], 0.065),
    ("foot_L", [0.0, -0.02, 0.06], 0.06),
    ("thigh_R", [0.0, -0.11, 0.0], 0.085),
    ("thigh_R", [0.0, -0.32, 0.0], 0.075),
    ("shin_R", [0.0, -0.2, 0.0], 0.065),
    ("foot_R", [0.0, -0.02, 0.06], 0.06),
];

/// The mannequin model: one skinned primitive, one clip ("Walk", one lap of the circle).
#[must_use]
pub fn mannequin() -> Model {
    let nodes: Vec<Node> = NODES
        .iter()
        .map(|&(name, parent, t)| Node {
            name: name.to_string(),
            parent,
            rest: Trs { translation: Vec3::from(t), ..Trs::IDENTITY },
        })
        .collect();
    let parents: Vec<Option<usize>> = nodes.iter().map(|n| n.parent).collect();
    // The table lists parents before children, so the order always exists.
    let order = topological_order(&parents).unwrap_or_else(|| (0..nodes.len()).collect());
    let local: Vec<Trs> = nodes.iter().map(|n| n.rest).collect();
    let bind = crate::asset::compose_hierarchy(&nodes, &order, &local);

    let (mut vertices, mut indices) = (Vec::new(), Vec::new());
    for &(node, center, radii) in &PARTS {
        let model_from_part = bind[node] * Mat4::from_translation(Vec3::from(center));
        append_ellipsoid(&mut vertices, &mut indices, Vec3::from(radii), model_from_part, (node - 1) as u32);
    }
    let joints: Vec<usize> = (1..nodes.len()).collect();
    let inverse_bind = joints.iter().map(|&j| bind[j].inverse()).collect();
    Model {
        name: "mannequin".to_string(),
        primitives: vec![Primitive {
            name: "mannequin: body".to_string(),
            vertices,
            indices,
            albedo: Vec3::ONE,
            texture: None,
            binding: Binding::Skin(0),
        }],
        skins: vec![Skin { joints, inverse_bind }],
        clips: vec![walk_clip(&nodes)],
        nodes,
        order,
    }
}

/// The mannequin's explicit rig (16 spheres).
#[must_use]
pub fn mannequin_rig() -> Rig {
    let mut rig = Rig::new();
    for &(joint, offset, radius) in &RIG {
        rig.entry(joint.to_string()).or_default().push(RigSphere { offset, radius, albedo: None });
    }
    rig
}

/// Joint angles of the gait at phase `p` (radians, one cycle per 2 pi) for one side; the
/// other side uses `p + pi`. Positive pitch about +X swings a hanging limb backward.
struct Gait {
    thigh: f32,
    knee: f32,
    foot: f32,
    arm: f32,
    elbow: f32,
}

fn gait(p: f32) -> Gait {
    let thigh = -0.36 * p.sin();
    // The knee bends most in mid-swing, when the thigh moves forward (cos p > 0).
    let knee = 0.08 + 0.7 * p.cos().max(0.0).powi(2);
    Gait {
        thigh,
        knee,
        foot: -0.8 * (thigh + knee),
        arm: 0.3 * p.sin(),
        elbow: -(0.25 + 0.15 * (0.5 + 0.5 * p.sin())),
    }
}

/// One lap of the circle, sampled at [`KEY_RATE`] with linear interpolation.
fn walk_clip(nodes: &[Node]) -> Clip {
    let duration = STRIDE_PERIOD * CYCLES_PER_LAP as f32;
    let keys = (duration * KEY_RATE).round() as usize;
    let times: Vec<f32> = (0..=keys).map(|k| k as f32 * duration / keys as f32).collect();
    let node = |name: &str| nodes.iter().position(|n| n.name == name).unwrap_or(0);
    let rest = |name: &str| nodes[node(name)].rest.translation;
    let mut channels = Vec::new();
    let mut push = |name: &str, property, f: &dyn Fn(f32) -> Vec4| {
        let values = times.iter().map(|&t| f(t)).collect();
        channels.push(Channel {
            node: node(name),
            property,
            interpolation: Interpolation::Linear,
            times: times.clone(),
            values,
        });
    };
    let phase = |t: f32| TAU * t / STRIDE_PERIOD;
    let quat = |q: Quat| Vec4::from(q);
    // Counter-clockwise seen from above: position R (cos a, 0, -sin a), heading the tangent.
    push("root", Property::Translation, &|t| {
        let a = TAU * t / duration;
        Vec4::new(WALK_RADIUS * a.cos(), 0.0, -WALK_RADIUS * a.sin(), 0.0)
    });
    push("root", Property::Rotation, &|t| quat(Quat::from_rotation_y(PI + TAU * t / duration)));
    push("hips", Property::Translation, &|t| {
        (rest("hips") + Vec3::new(0.0, 0.025 * (2.0 * phase(t)).cos(), 0.0)).extend(0.0)
    });
    push("hips", Property::Rotation, &|t| quat(Quat::from_rotation_y(0.08 * phase(t).sin())));
    push("chest", Property::Rotation, &|t| quat(Quat::from_rotation_y(-0.14 * phase(t).sin())));
    for (side, offset, splay) in [("L", 0.0, 0.1f32), ("R", PI, -0.1f32)] {
        let g = move |t: f32| gait(phase(t) + offset);
        push(&format!("thigh_{side}"), Property::Rotation, &|t| quat(Quat::from_rotation_x(g(t).thigh)));
        push(&format!("shin_{side}"), Property::Rotation, &|t| quat(Quat::from_rotation_x(g(t).knee)));
        push(&format!("foot_{side}"), Property::Rotation, &|t| quat(Quat::from_rotation_x(g(t).foot)));
        push(&format!("upper_arm_{side}"), Property::Rotation, &|t| {
            quat(Quat::from_rotation_z(splay) * Quat::from_rotation_x(g(t).arm))
        });
        push(&format!("forearm_{side}"), Property::Rotation, &|t| quat(Quat::from_rotation_x(g(t).elbow)));
    }
    Clip::new("Walk".to_string(), channels)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_walk_follows_the_circle_facing_its_tangent() {
        let m = mannequin();
        let clip = m.clip_index("Walk");
        let d = m.clips[0].duration();
        assert!((d - 8.0).abs() < 1e-6);
        for t in [0.0, 1.3, 4.0, 7.7] {
            let world = m.model_from_nodes(&m.local_pose(clip, t));
            let root = world[0].transform_point3(Vec3::ZERO);
            assert!((root.length() - WALK_RADIUS).abs() < 1e-3, "t = {t}: {root}");
            // Facing (+Z of the root) is the direction of travel d/dt (cos a, 0, -sin a).
            let a = TAU * t / d;
            let tangent = Vec3::new(-a.sin(), 0.0, -a.cos());
            let facing = world[0].transform_vector3(Vec3::Z);
            assert!(facing.dot(tangent) > 0.999, "t = {t}: {facing} vs {tangent}");
        }
    }

    #[test]
    fn the_feet_stay_near_the_ground_and_the_head_near_its_height() {
        let m = mannequin();
        let mut lowest = f32::INFINITY;
        for k in 0..40 {
            let world = m.model_from_nodes(&m.local_pose(Some(0), k as f32 * 0.025));
            let feet =
                ["foot_L", "foot_R"].map(|n| world[m.node_index(n).unwrap()].transform_point3(Vec3::ZERO).y);
            lowest = lowest.min(feet[0].min(feet[1]));
            let head = world[m.node_index("head").unwrap()].transform_point3(Vec3::ZERO).y;
            assert!((head - 1.53).abs() < 0.06, "head at {head}");
        }
        // The ankles (5 cm above the soles in the rest pose) reach within a few cm of it.
        assert!(lowest > -0.02 && lowest < 0.1, "{lowest}");
    }
}
