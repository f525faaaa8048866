//! A loaded model (from glTF, OBJ or built in code): node hierarchy, primitives, skins
//! and animation clips, and its evaluation at a time `t` into skinning palettes.
//!
//! Palettes follow the glTF 2.0 skinning rules: a skinned primitive's vertices are in the
//! skin's bind space and `palette[j] = world_from_node(joint_j) * inverse_bind_j`; the
//! transform of the node that holds the skinned mesh is ignored (glTF 2.0 spec, section
//! 3.7.3.3). An unskinned primitive gets the one-matrix palette `world_from_node(node)`.

use std::sync::Arc;

use glam::{Mat3, Mat4, Vec3};

use crate::animation::{Clip, Trs};
use crate::model::{SkinnedVertex, Texture};

/// One node of the hierarchy.
#[derive(Clone, Debug, PartialEq)]
pub struct Node {
    pub name: String,
    pub parent: Option<usize>,
    /// The local transform when no animation drives it.
    pub rest: Trs,
}

/// What skins a primitive.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Binding {
    /// Skinned by skin `i`; vertex joint indices index that skin's joints.
    Skin(usize),
    /// Rigidly attached to node `i` (vertex joints are all 0).
    Node(usize),
}

/// A triangle list with one material.
#[derive(Clone, Debug, PartialEq)]
pub struct Primitive {
    pub name: String,
    pub vertices: Vec<SkinnedVertex>,
    pub indices: Vec<u32>,
    /// Linear base colour (glTF `baseColorFactor` or OBJ `Kd`).
    pub albedo: Vec3,
    pub texture: Option<Arc<Texture>>,
    pub binding: Binding,
}

/// A glTF skin: joints (node indices) and their inverse bind matrices.
#[derive(Clone, Debug, PartialEq)]
pub struct Skin {
    pub joints: Vec<usize>,
    /// `joint_from_bind`, one per joint.
    pub inverse_bind: Vec<Mat4>,
}

/// A model: the unit a scene instantiates (one file, or one built-in character).
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    /// For labels ("CesiumMan").
    pub name: String,
    pub nodes: Vec<Node>,
    /// Node indices with every parent before its children.
    pub order: Vec<usize>,
    pub primitives: Vec<Primitive>,
    pub skins: Vec<Skin>,
    pub clips: Vec<Clip>,
}

impl Model {
    /// Index of the node called `name`.
    #[must_use]
    pub fn node_index(&self, name: &str) -> Option<usize> {
        self.nodes.iter().position(|n| n.name == name)
    }

    /// Index of the clip called `name`.
    #[must_use]
    pub fn clip_index(&self, name: &str) -> Option<usize> {
        self.clips.iter().position(|c| c.name == name)
    }

    /// Local transforms of every node with clip `clip` applied at scene time `t` (looped).
    #[must_use]
    pub fn local_pose(&self, clip: Option<usize>, t: f32) -> Vec<Trs> {
        let mut local: Vec<Trs> = self.nodes.iter().map(|n| n.rest).collect();
        if let Some(clip) = clip.and_then(|c| self.clips.get(c)) {
            clip.apply(clip.looped_time(t), &mut local);
        }
        local
    }

    /// `model_from_node` for every node, composing local transforms down the hierarchy.
    #[must_use]
    pub fn model_from_nodes(&self, local: &[Trs]) -> Vec<Mat4> {
        compose_hierarchy(&self.nodes, &self.order, local)
    }

    /// The palette of `binding` given `world_from_node` for every node.
    #[must_use]
    pub fn palette(&self, binding: Binding, world_from_node: &[Mat4]) -> Vec<Mat4> {
        match binding {
            Binding::Skin(s) => {
                let skin = &self.skins[s];
                skin.joints
                    .iter()
                    .zip(&skin.inverse_bind)
                    .map(|(&j, ibm)| world_from_node[j] * *ibm)
                    .collect()
            }
            Binding::Node(n) => vec![world_from_node[n]],
        }
    }

    /// The distinct palettes the primitives use, in first-use order.
    #[must_use]
    pub fn bindings(&self) -> Vec<Binding> {
        let mut out = Vec::new();
        for p in &self.primitives {
            if !out.contains(&p.binding) {
                out.push(p.binding);
            }
        }
        out
    }

    /// `model_from_local` of the space a vertex of `binding`'s joint `joint` is fitted in,
    /// in the bind pose: `inverse(inverse_bind)` for skins, the rest transform for nodes.
    #[must_use]
    pub fn bind_model_from_node(
        &self,
        binding: Binding,
        joint: usize,
        rest_model_from_node: &[Mat4],
    ) -> Mat4 {
        match binding {
            Binding::Skin(s) => self.skins[s].inverse_bind[joint].inverse(),
            Binding::Node(n) => rest_model_from_node[n],
        }
    }

    /// The node a joint of `binding` refers to.
    #[must_use]
    pub fn joint_node(&self, binding: Binding, joint: usize) -> usize {
        match binding {
            Binding::Skin(s) => self.skins[s].joints[joint],
            Binding::Node(n) => n,
        }
    }
}

/// `model_from_node` for every node given parents-first `order` and local transforms.
#[must_use]
pub fn compose_hierarchy(nodes: &[Node], order: &[usize], local: &[Trs]) -> Vec<Mat4> {
    let mut world = vec![Mat4::IDENTITY; nodes.len()];
    for &i in order {
        let m = local[i].matrix();
        world[i] = match nodes[i].parent {
            Some(p) => world[p] * m,
            None => m,
        };
    }
    world
}

/// Uniform scale of a transform: the mean length of its three basis columns.
#[must_use]
pub fn uniform_scale(m: &Mat4) -> f32 {
    let m3 = Mat3::from_mat4(*m);
    (m3.x_axis.length() + m3.y_axis.length() + m3.z_axis.length()) / 3.0
}

/// Parents-first order of nodes given their parents; `None` if the parents form a cycle.
#[must_use]
pub fn topological_order(parents: &[Option<usize>]) -> Option<Vec<usize>> {
    let n = parents.len();
    let mut children = vec![Vec::new(); n];
    let mut roots = Vec::new();
    for (i, p) in parents.iter().enumerate() {
        match *p {
            Some(p) if p < n => children[p].push(i),
            Some(_) => return None,
            None => roots.push(i),
        }
    }
    let mut order = Vec::with_capacity(n);
    let mut stack: Vec<usize> = roots.into_iter().rev().collect();
    while let Some(i) = stack.pop() {
        order.push(i);
        stack.extend(children[i].iter().rev());
    }
    (order.len() == n).then_some(order)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn topological_order_puts_parents_first_and_rejects_cycles() {
        let order = topological_order(&[Some(2), None, Some(1), Some(0)]).unwrap();
        let pos = |i: usize| order.iter().position(|&x| x == i).unwrap();
        assert!(pos(1) < pos(2) && pos(2) < pos(0) && pos(0) < pos(3));
        assert!(topological_order(&[Some(1), Some(0)]).is_none());
        assert!(topological_order(&[Some(5)]).is_none());
    }
}
