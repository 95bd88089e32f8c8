//! A generated serial chain of any length (issue 10, item 5: long chains must build in about
//! linear time), shared by `tests/urdf_dynamics.rs`, `benches/dynamics.rs` and the CLI tests.
//! Generated rather than committed: a 1000-joint URDF is half a megabyte.

use std::fmt::Write as _;

/// URDF text of `n` revolute joints in series; the axes cycle through z, y, x and every joint
/// origin is turned, so no two joints are parallel and no entry of `M(q)` is structurally zero.
pub fn long_chain_urdf(n: usize) -> String {
    let mut s = format!("<robot name=\"chain{n}\">\n<link name=\"base\"/>\n");
    for i in 0..n {
        let parent = if i == 0 {
            "base".to_string()
        } else {
            format!("l{}", i - 1)
        };
        let axis = ["0 0 1", "0 1 0", "1 0 0"][i % 3];
        let _ = writeln!(
            s,
            "<link name=\"l{i}\"><inertial><origin xyz=\"0.05 0 0.02\"/><mass value=\"1\"/>\
             <inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"/>\
             </inertial></link>\n\
             <joint name=\"j{i}\" type=\"revolute\"><parent link=\"{parent}\"/>\
             <child link=\"l{i}\"/><origin xyz=\"0.1 0 0.05\" rpy=\"0.1 0.2 0.3\"/>\
             <axis xyz=\"{axis}\"/><limit lower=\"-2\" upper=\"2\" effort=\"10\" velocity=\"2\"/>\
             </joint>"
        );
    }
    s + "</robot>\n"
}
