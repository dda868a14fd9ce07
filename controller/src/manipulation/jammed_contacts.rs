//! The rapier rollout model's hand contacts that jam: a contact whose normal lies nearly
//! across its point's path (|n . J| below a fifth of |J|, the reduced model's rule, [`jams`]) can
//! move the object only by turning it fast for a little depth (depth / (n . J)), and the
//! kinematic hand, which nothing stops, presses on regardless. rapier solves that contact
//! exactly so: the hook of a hand sliding 1.5 mm a step along the dishwasher flap's bar into
//! a standoff (a face normal along the hinge) flung the flap from 0.30 rad to 1068 rad in one
//! step, then against its stop at 1.62. Samples that did so found the flap at its target, and
//! the planner steered the world's hand into a standoff, where the world's finite-force arm
//! only jams. The hook takes such contacts out of the solver and reports their depth, which
//! the model counts as blocked, as the reduced model does.

use super::geometry::dot;
use super::object_model::ObjectModel;
use super::reduced::jams;
use rapier3d::prelude::*;
use std::sync::atomic::{AtomicU64, Ordering};

/// The physics hook: jammed hand contacts out of the solver, each copy's deepest penetration
/// kept.
pub(crate) struct JammedContacts {
    /// The object at its own place, whose point Jacobian gives each contact point's path.
    object: ObjectModel,
    /// Each copy's hand body and where the copy stands from the object's own place, in copy
    /// order.
    hands: Vec<(RigidBodyHandle, [f64; 3])>,
    /// Per copy, the deepest penetration of a jammed contact since [`Self::take_deepest`]
    /// (the bits of a non-negative f64, which order as the numbers do).
    deepest: Vec<AtomicU64>,
}

impl JammedContacts {
    /// The hook for `object` and the copies' hands `hands` (body, offset).
    pub fn new(object: ObjectModel, hands: Vec<(RigidBodyHandle, [f64; 3])>) -> Self {
        let deepest = hands.iter().map(|_| AtomicU64::new(0)).collect();
        Self {
            object,
            hands,
            deepest,
        }
    }

    /// The deepest penetration (m; 0: none) of a contact of copy `c` taken out since the last
    /// call.
    pub fn take_deepest(&self, c: usize) -> f64 {
        f64::from_bits(self.deepest[c].swap(0, Ordering::Relaxed))
    }
}

impl PhysicsHooks for JammedContacts {
    fn modify_solver_contacts(&self, context: &mut ContactModificationContext) {
        let (b1, b2) = (context.rigid_body1, context.rigid_body2);
        let Some((c, hand_first, offset)) =
            self.hands.iter().enumerate().find_map(|(c, &(h, o))| {
                if b1 == Some(h) {
                    Some((c, true, o))
                } else if b2 == Some(h) {
                    Some((c, false, o))
                } else {
                    None
                }
            })
        else {
            return;
        };
        let Some(m) = context.rigid_mut() else {
            return;
        };
        let n = [m.normal.x as f64, m.normal.y as f64, m.normal.z as f64];
        let mut deepest: f64 = 0.0;
        m.solver_contacts.retain(|contact| {
            // the anchors are world points inside the hook; the object's side is the other's
            let p = if hand_first {
                contact.anchor2
            } else {
                contact.anchor1
            };
            let j = self.object.point_jacobian([
                p.x as f64 - offset[0],
                p.y as f64 - offset[1],
                p.z as f64 - offset[2],
            ]);
            let jammed = jams(dot(n, j), j);
            if jammed {
                deepest = deepest.max(-contact.dist as f64);
            }
            !jammed
        });
        if deepest > 0.0 {
            self.deepest[c].fetch_max(deepest.to_bits(), Ordering::Relaxed);
        }
    }
}
