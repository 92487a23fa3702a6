//! The forces of the loop-closing joints at the equilibrium, as a report table and JSON.
//!
//! With `M q̈ + Φ_qᵀ λ = Q`, a pin's force on the body of its first point is `F = −λ` (world
//! `x, y`), a slider's normal force `−λ` ([`mbody_core::joints`]). A tree model has none, and
//! the part is left out.

use serde_json::{Value, json};

use super::Study;
use crate::report::{Block, Table, sig};

impl Study {
    /// The joint forces' table after part 2, when the model closes loops.
    pub(super) fn joint_forces_part(&self) -> Vec<Block> {
        let joints = &self.equilibrium.joints;
        if joints.is_empty() {
            return Vec::new();
        }
        let mut t = Table::new(
            "Joint forces at the equilibrium (on the body of the joint's first point)",
            &[
                "joint",
                "bodies",
                "F_x (N)",
                "F_y (N)",
                "|F| (N)",
                "normal (N)",
            ],
        );
        for j in joints {
            let (fx, fy, size) = j.force.map_or_else(
                || ("".to_string(), "".to_string(), "".to_string()),
                |f| (sig(f[0], 5), sig(f[1], 5), sig(f[0].hypot(f[1]), 5)),
            );
            t.row([
                j.name.clone(),
                j.bodies.join(", "),
                fx,
                fy,
                size,
                j.normal_force.map_or_else(String::new, |n| sig(n, 5)),
            ]);
        }
        vec![
            Block::Paragraph(
                "The loop equations hold with the multipliers λ of M q̈ + Φ_qᵀ λ = Q; a pin \
                 pushes the body of its first point with F = −λ."
                    .into(),
            ),
            Block::Table(t),
        ]
    }

    /// The `joint_forces` array of the JSON (empty for a tree model).
    pub(super) fn joint_forces_json(&self) -> Value {
        self.equilibrium
            .joints
            .iter()
            .map(|j| {
                json!({
                    "name": j.name,
                    "bodies": j.bodies,
                    "multipliers": j.multipliers,
                    "force": j.force,
                    "normal_force": j.normal_force,
                })
            })
            .collect()
    }
}
