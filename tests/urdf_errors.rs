//! Issue 3: every URDF error case gives a typed error with a message naming the element at
//! fault — never a panic — and fixed joints are merged into their parent body correctly.

use nalgebra::{Matrix3, SVector, Vector3};
use robots::{
    dynamics::crba::crba, dynamics::observer_terms, ChainData, JointKind, SerialChain, UrdfError,
};

const UR5: &str = include_str!("../robots/urdf/ur5_robot.urdf");

fn inertial(mass: &str, ixx: &str, iyy: &str, izz: &str) -> String {
    format!(
        r#"<inertial><mass value="{mass}"/><origin xyz="0 0 0.1" rpy="0 0 0"/><inertia ixx="{ixx}" ixy="0" ixz="0" iyy="{iyy}" iyz="0" izz="{izz}"/></inertial>"#
    )
}

fn good_inertial() -> String {
    inertial("1.0", "0.02", "0.02", "0.01")
}

/// base —j1(revolute z)→ l1 —j2(revolute y)→ l2, with pieces replaceable by the test.
fn two_link(l2_inertial: &str, j2_type: &str, j2_axis: &str, extra: &str) -> String {
    format!(
        r#"<?xml version="1.0"?>
<robot name="two">
  <link name="base"/>
  <link name="l1">{gi}</link>
  <link name="l2">{l2_inertial}</link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
  <joint name="j2" type="{j2_type}"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.3" rpy="0 0 0"/><axis xyz="{j2_axis}"/><limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
  {extra}
</robot>"#,
        gi = good_inertial()
    )
}

fn load2(text: &str) -> Result<SerialChain<f64, 2>, UrdfError> {
    SerialChain::<f64, 2>::from_urdf_str(text)
}

fn err_msg(r: Result<SerialChain<f64, 2>, UrdfError>) -> (UrdfError, String) {
    let e = r.expect_err("must be rejected");
    let m = e.to_string();
    (e, m)
}

#[test]
fn valid_two_link_loads() {
    let m = load2(&two_link(&good_inertial(), "revolute", "0 1 0", "")).unwrap();
    assert_eq!(m.joints[1].kind, JointKind::Revolute);
    let p = load2(&two_link(&good_inertial(), "prismatic", "0 0 2", "")).unwrap();
    assert_eq!(p.joints[1].kind, JointKind::Prismatic);
    assert_eq!(
        p.joints[1].axis,
        Vector3::new(0.0, 0.0, 1.0),
        "axis normalised"
    );
    assert!(load2(&two_link(&good_inertial(), "continuous", "0 1 0", "")).is_ok());
}

#[test]
fn dof_mismatch() {
    let e = SerialChain::<f64, 5>::from_urdf_str(UR5).unwrap_err();
    assert!(matches!(
        e,
        UrdfError::DofMismatch {
            expected: 5,
            found: 6,
            ..
        }
    ));
    let m = e.to_string();
    assert!(
        m.contains("6 moving joints") && m.contains("expects 5") && m.contains("wrist_3_joint"),
        "{m}"
    );
}

#[test]
fn ambiguous_chain() {
    let extra = format!(
        r#"<link name="l3">{}</link><joint name="j3" type="revolute"><parent link="l1"/><child link="l3"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#,
        good_inertial()
    );
    let (e, m) = err_msg(load2(&two_link(
        &good_inertial(),
        "revolute",
        "0 1 0",
        &extra,
    )));
    assert!(matches!(e, UrdfError::Ambiguous { .. }), "{e:?}");
    assert!(
        m.contains("`l1`") && m.contains("j2") && m.contains("j3"),
        "{m}"
    );
}

#[test]
fn broken_chain_missing_link() {
    let extra = r#"<joint name="j3" type="fixed"><parent link="l2"/><child link="ghost"/></joint>"#;
    let (e, m) = err_msg(load2(&two_link(
        &good_inertial(),
        "revolute",
        "0 1 0",
        extra,
    )));
    assert!(matches!(e, UrdfError::MissingLink { .. }), "{e:?}");
    assert!(
        m.contains("`j3`") && m.contains("`ghost`") && m.contains("child"),
        "{m}"
    );
}

#[test]
fn two_roots_and_no_root() {
    let (e, m) = err_msg(load2(&two_link(
        &good_inertial(),
        "revolute",
        "0 1 0",
        r#"<link name="stray"/>"#,
    )));
    assert!(matches!(e, UrdfError::Root { .. }), "{e:?}");
    assert!(m.contains("base") && m.contains("stray"), "{m}");
    let cycle = r#"<robot name="c"><link name="a"/><link name="b"/>
        <joint name="ab" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
        <joint name="ba" type="revolute"><parent link="b"/><child link="a"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#;
    let (e, _) = err_msg(load2(cycle));
    assert!(
        matches!(e, UrdfError::Root { ref roots } if roots.is_empty()),
        "{e:?}"
    );
}

#[test]
fn link_with_two_parents() {
    let extra = r#"<joint name="j3" type="fixed"><parent link="base"/><child link="l2"/></joint>"#;
    let (e, m) = err_msg(load2(&two_link(
        &good_inertial(),
        "revolute",
        "0 1 0",
        extra,
    )));
    assert!(matches!(e, UrdfError::TwoParents { .. }), "{e:?}");
    assert!(
        m.contains("`l2`") && m.contains("j2") && m.contains("j3"),
        "{m}"
    );
}

#[test]
fn missing_or_nonpositive_inertial() {
    let (e, m) = err_msg(load2(&two_link("", "revolute", "0 1 0", "")));
    assert!(matches!(e, UrdfError::MissingInertial { .. }), "{e:?}");
    assert!(
        m.contains("`l2`") && m.contains("`j2`") && m.contains("mass"),
        "{m}"
    );
    let (e, m) = err_msg(load2(&two_link(
        &inertial("0", "0.02", "0.02", "0.01"),
        "revolute",
        "0 1 0",
        "",
    )));
    assert!(
        matches!(e, UrdfError::MissingInertial { mass, .. } if mass == 0.0),
        "{e:?}: {m}"
    );
    let (e, m) = err_msg(load2(&two_link(
        &inertial("-2", "0.02", "0.02", "0.01"),
        "revolute",
        "0 1 0",
        "",
    )));
    assert!(matches!(e, UrdfError::NegativeMass { .. }), "{e:?}");
    assert!(m.contains("-2"), "{m}");
}

#[test]
fn nonphysical_inertia() {
    let (e, m) = err_msg(load2(&two_link(
        &inertial("1", "-0.02", "0.02", "0.01"),
        "revolute",
        "0 1 0",
        "",
    )));
    assert!(matches!(e, UrdfError::NonPhysicalInertia { .. }), "{e:?}");
    assert!(m.contains("`l2`") && m.contains("positive definite"), "{m}");
    let (e, m) = err_msg(load2(&two_link(
        &inertial("1", "0.01", "0.01", "0.03"),
        "revolute",
        "0 1 0",
        "",
    )));
    assert!(matches!(e, UrdfError::NonPhysicalInertia { .. }), "{e:?}");
    assert!(m.contains("triangle inequality"), "{m}");
}

#[test]
fn non_finite_values() {
    let (e, m) = err_msg(load2(&two_link(
        &inertial("NaN", "0.02", "0.02", "0.01"),
        "revolute",
        "0 1 0",
        "",
    )));
    assert!(matches!(e, UrdfError::NotFinite { .. }), "{e:?}");
    assert!(m.contains("`l2`") && m.contains("inertial"), "{m}");
    let text = two_link(&good_inertial(), "revolute", "0 1 0", "")
        .replace(r#"xyz="0 0 0.3""#, r#"xyz="0 inf 0.3""#);
    let (e, m) = err_msg(load2(&text));
    assert!(matches!(e, UrdfError::NotFinite { .. }), "{e:?}");
    assert!(m.contains("`j2`") && m.contains("origin"), "{m}");
}

#[test]
fn unsupported_joint_and_bad_axis() {
    let (e, m) = err_msg(load2(&two_link(&good_inertial(), "floating", "0 1 0", "")));
    assert!(matches!(e, UrdfError::UnsupportedJoint { .. }), "{e:?}");
    assert!(m.contains("`j2`") && m.contains("floating"), "{m}");
    let (e, m) = err_msg(load2(&two_link(&good_inertial(), "revolute", "0 0 0", "")));
    assert!(matches!(e, UrdfError::InvalidAxis { .. }), "{e:?}");
    assert!(m.contains("`j2`"), "{m}");
}

#[test]
fn malformed_xml_and_missing_file() {
    let (e, _) = err_msg(load2("<robot name='x'><link name='a'>"));
    assert!(matches!(e, UrdfError::Parse { .. }), "{e:?}");
    let e = SerialChain::<f64, 6>::from_urdf_file("/nonexistent/arm.urdf").unwrap_err();
    assert!(matches!(e, UrdfError::Io { .. }));
    assert!(e.to_string().contains("/nonexistent/arm.urdf"));
}

/// A link fixed to l2 at (0.2, 0, 0) with mass 0.5 and inertia diag(1e-3) is merged into l2's
/// body: the same M and G as one body with the parallel-axis combination (relative 1e-12).
#[test]
fn fixed_links_are_merged() {
    let extra = r#"<link name="tool"><inertial><mass value="0.5"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
        <joint name="tool_fixed" type="fixed"><parent link="l2"/><child link="tool"/><origin xyz="0.2 0 0" rpy="0 0 0"/></joint>"#;
    let merged = load2(&two_link(&good_inertial(), "revolute", "0 1 0", extra)).unwrap();
    let mut manual = load2(&two_link(&good_inertial(), "revolute", "0 1 0", "")).unwrap();
    // Body 2: 1 kg at (0, 0, 0.1) with diag(0.02, 0.02, 0.01), plus 0.5 kg at (0.2, 0, 0).
    let (m1, c1, i1) = (
        1.0,
        Vector3::new(0.0, 0.0, 0.1),
        Matrix3::from_diagonal(&Vector3::new(0.02, 0.02, 0.01)),
    );
    let (m2, c2, i2) = (
        0.5,
        Vector3::new(0.2, 0.0, 0.0),
        Matrix3::from_diagonal(&Vector3::repeat(0.001)),
    );
    let m = m1 + m2;
    let c = (c1 * m1 + c2 * m2) / m;
    let shift = |mass: f64, d: Vector3<f64>| {
        (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * mass
    };
    manual.joints[1].mass = m;
    manual.joints[1].com = c;
    manual.joints[1].inertia = i1 + shift(m1, c1 - c) + i2 + shift(m2, c2 - c);
    let mut d = ChainData::new();
    let q = SVector::<f64, 2>::new(0.3, -0.8);
    let (a, b) = (crba(&merged, &mut d, &q), crba(&manual, &mut d, &q));
    assert!((a - b).norm() < 1e-12 * b.norm());
    let (ga, gb) = (
        observer_terms::gravity(&merged, &mut d, &q),
        observer_terms::gravity(&manual, &mut d, &q),
    );
    assert!((ga - gb).norm() < 1e-12 * gb.norm());
}

/// URDF link and joint names are unique; a repeated one is an error naming it (urdf-rs keeps
/// both, and a later lookup by name would silently take one).
#[test]
fn duplicate_names_are_rejected() {
    let text = two_link(
        &good_inertial(),
        "revolute",
        "0 1 0",
        &format!("<link name=\"l1\">{}</link>", good_inertial()),
    );
    let (e, m) = err_msg(load2(&text));
    assert!(
        matches!(e, UrdfError::DuplicateName { kind: "link", .. }),
        "{m}"
    );
    assert!(m.contains("`l1`"), "{m}");
}

/// A file nested 20 000 elements deep is an error, not a stack overflow in the parser.
#[test]
fn deep_nesting_is_an_error() {
    let text = format!(
        "<robot name=\"r\">{}{}</robot>",
        "<a>".repeat(20_000),
        "</a>".repeat(20_000)
    );
    let (e, m) = err_msg(load2(&text));
    assert!(matches!(e, UrdfError::TooDeep { .. }), "{m}");
}

/// An XML file that is not a robot says so (instead of reporting a cycle or a missing root).
#[test]
fn xml_that_is_not_a_robot_says_so() {
    let (e, m) = err_msg(load2("<?xml version=\"1.0\"?><svg><rect/></svg>"));
    assert!(matches!(e, UrdfError::NotARobot { .. }), "{m}");
    assert!(m.contains("<svg>"), "{m}");
}

/// Issue 17: a joint's `<limit>` is read (the input check bounds |q̇| and |τ| by it), a
/// missing or zero one is "not given", and a negative or non-finite one is an error naming
/// the joint and the attribute.
#[test]
fn joint_limits_are_read_and_checked() {
    let text = two_link(&good_inertial(), "revolute", "0 1 0", "");
    let spec = robots::model::urdf::chain_from_urdf_str(&text).unwrap();
    let limits: Vec<(Option<f64>, Option<f64>)> = spec
        .joints
        .iter()
        .map(|j| (j.velocity_limit, j.effort_limit))
        .collect();
    assert_eq!(limits, [(Some(1.0), Some(10.0)); 2]);
    let zero = text.replacen(
        r#"effort="10" velocity="1""#,
        r#"effort="0" velocity="0""#,
        1,
    );
    let spec = robots::model::urdf::chain_from_urdf_str(&zero).unwrap();
    assert_eq!(
        (spec.joints[0].velocity_limit, spec.joints[0].effort_limit),
        (None, None)
    );
    for (bad, attribute) in [
        (r#"effort="-10" velocity="1""#, "effort"),
        (r#"effort="10" velocity="nan""#, "velocity"),
        (r#"effort="inf" velocity="1""#, "effort"),
    ] {
        let text = text.replacen(r#"effort="10" velocity="1""#, bad, 1);
        let (e, m) = err_msg(load2(&text));
        assert!(
            matches!(&e, UrdfError::InvalidLimit { joint, attribute: a, .. } if joint == "j1" && *a == attribute),
            "{bad}: {e:?}"
        );
        assert!(m.contains("j1") && m.contains(attribute), "{m}");
    }
    // The UR5's: 150 N·m and 3.15 rad/s on joints 1–3, 28 N·m and 3.2 rad/s on the wrist.
    let spec = robots::model::urdf::chain_from_urdf_str(UR5).unwrap();
    let effort: Vec<Option<f64>> = spec.joints.iter().map(|j| j.effort_limit).collect();
    assert_eq!(effort, robots::model::builtin::UR5_EFFORT_LIMITS);
    assert_eq!(effort[1], Some(150.0));
    assert_eq!(effort[5], Some(28.0));
}

/// A declaration of the reserved prefix `xmlns` (XML Namespaces 1.0, section 3) made the URDF
/// parser behind `urdf-rs` panic ("No namespace prefix bound"; found by the `urdf` fuzz target,
/// kept as `fuzz/regressions/urdf/xmlns_prefix_minimal`). It is a parse error naming the
/// declaration, as are `xml` bound to another URI and an element named `xmlns:…`; `xml` bound
/// to its own URI and an ordinary prefix (`xacro`) still load.
#[test]
fn reserved_namespace_prefixes_are_parse_errors() {
    let valid = two_link(&good_inertial(), "revolute", "0 1 0", "");
    for (from, to, named) in [
        (
            "<robot name=\"two\">",
            "<robot name=\"two\" xmlns:xmlns=\"http://x\">",
            "xmlns:xmlns",
        ),
        (
            "<robot name=\"two\">",
            "<robot name=\"two\" xmlns:xml=\"http://x\">",
            "xmlns:xml",
        ),
        (
            "<link name=\"base\"/>",
            "<link name=\"base\"/><xmlns:a/>",
            "<xmlns:a>",
        ),
    ] {
        let (e, m) = err_msg(load2(&valid.replace(from, to)));
        assert!(matches!(e, UrdfError::Parse { .. }), "{to}: {e:?}");
        assert!(m.contains(named) && m.contains("reserved"), "{to}: {m}");
    }
    for to in [
        "<robot name=\"two\" xmlns:xml=\"http://www.w3.org/XML/1998/namespace\">",
        "<robot name=\"two\" xmlns:xacro=\"http://wiki.ros.org/xacro\">",
    ] {
        let r = load2(&valid.replace("<robot name=\"two\">", to));
        assert!(r.is_ok(), "{to}: {:?}", r.err());
    }
}
