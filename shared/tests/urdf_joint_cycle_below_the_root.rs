//! Regression (found by `fuzz/run urdf` in CI): a URDF with one root link plus a cycle of joints
//! elsewhere (`a` child of `b`, `b` child of `a`, `c` child of `a`) passed the one-root check,
//! and the chain from the root to the leaf `c` walked the cycle forever, growing its joint list
//! until the allocator gave up (a 2 GiB malloc). Loading now refuses the file and names the links
//! cut off from the root; a chain built from a hand-made description stops at the cycle.

use pathwise_shared::model::{ModelError, RobotDescription, SerialChain};

fn link(name: &str) -> String {
    format!(
        r#"<link name="{name}"><inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>"#
    )
}

fn joint(name: &str, parent: &str, child: &str) -> String {
    format!(
        r#"<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="10"/></joint>"#
    )
}

fn cyclic_urdf() -> String {
    let mut text = String::from(r#"<robot name="cyclic">"#);
    for l in ["root", "a", "b", "c"] {
        text += &link(l);
    }
    text += &joint("a_to_b", "a", "b");
    text += &joint("b_to_a", "b", "a");
    text += &joint("a_to_c", "a", "c");
    text + "</robot>"
}

#[test]
fn a_joint_cycle_cut_off_from_the_root_is_refused_on_loading() {
    let err = RobotDescription::from_urdf_str(&cyclic_urdf(), "cyclic.urdf").unwrap_err();
    let ModelError::NotATree { file, reason } = &err else {
        panic!("expected NotATree, got {err:?}");
    };
    assert_eq!(file.to_str(), Some("cyclic.urdf"));
    for l in ["\"a\"", "\"b\"", "\"c\""] {
        assert!(reason.contains(l), "{reason}");
    }
    assert!(err.to_string().contains("cycle"), "{err}");
}

#[test]
fn a_chain_through_a_cycle_in_a_hand_made_description_stops_with_an_error() {
    // the same links and joints, loaded without the cycle and then rewired by hand
    let mut text = String::from(r#"<robot name="rewired">"#);
    for l in ["root", "a", "b", "c"] {
        text += &link(l);
    }
    text += &joint("root_to_b", "root", "b");
    text += &joint("b_to_a", "b", "a");
    text += &joint("a_to_c", "a", "c");
    text += "</robot>";
    let mut desc = RobotDescription::from_urdf_str(&text, "rewired.urdf").unwrap();
    assert!(SerialChain::new(&desc, Some("root"), "c").is_ok());
    desc.joints[0].parent = "a".into(); // b's parent is now a: a -> b -> a
    let err = SerialChain::new(&desc, Some("root"), "c").unwrap_err();
    assert!(
        matches!(err, ModelError::NotATree { .. }),
        "expected NotATree, got {err:?}"
    );
    assert!(desc.check_tree().is_err());
}
