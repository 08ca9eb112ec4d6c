//! Keeping the fluid out of a body with dummy particles (method.md (6.7),
//! `body.reflect_crossings`).

use super::SimSpace;
use crate::body::Body;
use crate::boundary::MirrorWalls;
use crate::space::Coords;

/// `body.reflect_crossings`: a fluid particle that a stage carried into the body is put
/// back as the mirror walls put one back (method.md (6.7)): its position mirrored across
/// the tangent plane at the nearest surface point q, x → 2q − x, and its normal velocity
/// relative to the body reversed if it points inwards. Only points q whose mirror 2q − x
/// lies in the tank are exits: a face on a wall (a box standing on the floor) is not one.
/// Returns the reflections (0 or 1).
#[inline]
pub(super) fn reflect_from_body<S: SimSpace>(
    b: &Body<S>,
    walls: Option<&MirrorWalls<S>>,
    x: &mut S::Vector,
    u: &mut S::Vector,
) -> usize {
    if !S::inside_body(b, *x) {
        return 0;
    }
    let from = *x;
    let Some(q) = exit_point(b, walls, from) else {
        return 0;
    };
    let out = q - from;
    let depth = out.length();
    *x = q + out;
    if depth > 0.0 {
        let n = out / depth;
        let un = (*u - b.vel).dot(n);
        if un < 0.0 {
            *u -= n * (2.0 * un);
        }
    }
    1
}

/// The surface point nearest to `x` (inside `b`) through which a particle there leaves
/// into the tank: only points q whose mirror 2q − x lies in the tank are exits, so a face
/// on a mirror wall (a box standing on the floor) is not one.
#[inline]
fn exit_point<S: SimSpace>(
    b: &Body<S>,
    walls: Option<&MirrorWalls<S>>,
    x: S::Vector,
) -> Option<S::Vector> {
    S::body_exit(b, x, |q| walls.is_none_or(|m| m.holds(q + (q - x))))
}

/// The outward unit normal of the surface nearest to each dummy of `b` for `body.dummy_velocity
/// = "mirrored"` (method.md (6.8)): from the dummy to its [`exit_point`], the point
/// [`reflect_from_body`] would put a particle there back through. Zero for a dummy with no
/// exit (none in a body inside the tank).
pub(super) fn dummy_normals<S: SimSpace>(
    b: &Body<S>,
    walls: Option<&MirrorWalls<S>>,
) -> Vec<S::Vector> {
    b.dummies
        .pos
        .iter()
        .map(|&x| {
            exit_point(b, walls, x).map_or(S::Vector::ZERO, |q| {
                let out = q - x;
                let d = out.length();
                if d > 0.0 { out / d } else { S::Vector::ZERO }
            })
        })
        .collect()
}
