//! Turns of the translucent object and the opaque surfaces in the scene: degrees about x, then
//! y, then z (as the scene TOML's `rotate` turns a mesh at import), as rotation matrices. A
//! turn never re-bakes: everything else is turned into the object's bake frame
//! ([`crate::model::opaque::ObjectPlacement`]).

use glam::DMat3;

/// A turn: degrees about x, then y, then z (right-handed; a positive y turns +z towards +x).
pub type Turn = [f32; 3];

/// No turn.
pub const NO_TURN: Turn = [0.0; 3];

/// The rotation of `turn`, `Rz Ry Rx`: a vector of the turned thing's own frame into the
/// scene's.
pub fn turn_matrix([x, y, z]: Turn) -> DMat3 {
    let rad = |d: f32| (d as f64).to_radians();
    DMat3::from_rotation_z(rad(z)) * DMat3::from_rotation_y(rad(y)) * DMat3::from_rotation_x(rad(x))
}

/// Whether `turn` is about the vertical alone (the scene's +y stays the turned frame's).
pub fn is_upright(turn: Turn) -> bool {
    turn[0] == 0.0 && turn[2] == 0.0
}

/// A turn about the vertical alone, `yaw` degrees.
pub fn yaw(degrees: f32) -> Turn {
    [0.0, degrees, 0.0]
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    #[test]
    fn turns_go_about_x_then_y_then_z() {
        let m = turn_matrix([90.0, 0.0, 0.0]);
        assert!((m * DVec3::Y - DVec3::Z).length() < 1e-12);
        let m = turn_matrix(yaw(90.0));
        assert!((m * DVec3::Z - DVec3::X).length() < 1e-12, "+z towards +x");
        // x first, then y: +y to +z (about x), then +z to +x (about y).
        let m = turn_matrix([90.0, 90.0, 0.0]);
        assert!((m * DVec3::Y - DVec3::X).length() < 1e-12);
        assert!(is_upright(yaw(30.0)) && !is_upright([0.0, 0.0, 5.0]));
        assert_eq!(turn_matrix(NO_TURN), DMat3::IDENTITY);
    }
}
