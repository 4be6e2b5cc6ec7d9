//! Loading URDFs: joint types, chains, frozen and mimic joints, meshes, package resolution, and
//! every malformed input as a typed error.

use std::path::{Path, PathBuf};

use dynaplan_robot::{
    JointType, MeshMode, RobotError, ShapeGeometry, UrdfOptions, load_arm, load_arm_from_str,
};
use dynaplan_scenario::fixtures::fixture;
use nalgebra::Isometry3;

fn scratch_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dynaplan-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn load_str(text: &str) -> Result<dynaplan_robot::Arm, RobotError> {
    load_arm_from_str(text, Path::new("."), &UrdfOptions::default())
}

const TWO_LINK: &str = r#"<robot name="two">
  <link name="a"/>
  <joint name="j" type="revolute"><parent link="a"/><child link="b"/>
    <origin xyz="0 0 1" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <link name="b"/>
</robot>"#;

#[test]
fn shipped_arms_load() {
    let planar = load_arm(
        fixture("robots/planar_2dof/planar_2dof.urdf"),
        &UrdfOptions::default(),
    )
    .unwrap();
    assert_eq!(planar.dof(), 2);
    assert_eq!(planar.chain().link_count(), 4);
    assert_eq!(planar.shape_count(), 7);
    assert_eq!(planar.token_size(), 9);
    let iiwa = load_arm(
        fixture("robots/iiwa_description/urdf/iiwa7.urdf"),
        &UrdfOptions::default(),
    )
    .unwrap();
    assert_eq!(iiwa.dof(), 7);
    assert_eq!(iiwa.token_size(), 21);
    let lim: Vec<f64> = iiwa
        .chain()
        .upper_limits()
        .iter()
        .map(|u| u.to_degrees().round())
        .collect();
    assert_eq!(lim, vec![170.0, 120.0, 170.0, 120.0, 170.0, 120.0, 175.0]);
}

#[test]
fn every_joint_type_is_modelled() {
    let text = r#"<robot name="mix">
      <link name="l0"/><link name="l1"/><link name="l2"/><link name="l3"/><link name="l4"/>
      <joint name="rev" type="revolute"><parent link="l0"/><child link="l1"/><axis xyz="0 0 2"/>
        <limit lower="-0.5" upper="0.5" effort="1" velocity="1"/></joint>
      <joint name="cont" type="continuous"><parent link="l1"/><child link="l2"/><axis xyz="1 0 0"/></joint>
      <joint name="pri" type="prismatic"><parent link="l2"/><child link="l3"/><axis xyz="0 1 0"/>
        <limit lower="0" upper="0.3" effort="1" velocity="1"/></joint>
      <joint name="fix" type="fixed"><parent link="l3"/><child link="l4"/><origin xyz="1 0 0"/></joint>
    </robot>"#;
    let arm = load_str(text).unwrap();
    let types: Vec<JointType> = arm.chain().dofs().iter().map(|d| d.joint_type).collect();
    assert_eq!(
        types,
        vec![
            JointType::Revolute,
            JointType::Continuous,
            JointType::Prismatic
        ]
    );
    let d = &arm.chain().dofs()[1];
    assert!(
        (d.lower + std::f64::consts::PI).abs() < 1e-12
            && (d.upper - std::f64::consts::PI).abs() < 1e-12
    );
    // prismatic along y by 0.2, then the fixed offset 1 along x
    let poses = arm
        .forward_kinematics(&[0.0, 0.0, 0.2], &Isometry3::identity())
        .unwrap();
    let tip = poses[4].translation.vector;
    assert!(
        (tip - nalgebra::Vector3::new(1.0, 0.2, 0.0)).norm() < 1e-12,
        "{tip:?}"
    );
}

#[test]
fn third_party_tags_are_ignored() {
    let text = r#"<?xml version="1.0"?>
    <robot name="vendor" xmlns:xacro="http://www.ros.org/wiki/xacro">
      <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>
      <link name="base"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>
        <visual><geometry><box size="1 1 1"/></geometry><material name="grey"/></visual>
        <collision><geometry><box size="0.2 0.2 0.2"/></geometry></collision>
        <self_collision_checking><geometry><capsule radius="0.1" length="0.2"/></geometry></self_collision_checking>
      </link>
      <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
        <limit lower="-1" upper="1" effort="10" velocity="1"/>
        <safety_controller soft_lower_limit="-0.9" soft_upper_limit="0.9" k_position="10" k_velocity="1"/>
        <dynamics damping="0.1" friction="0.1"/><calibration rising="0.0"/></joint>
      <link name="arm"><collision><origin xyz="0 0 0.5"/><geometry><cylinder radius="0.05" length="1"/></geometry></collision></link>
      <transmission name="t1"><type>transmission_interface/SimpleTransmission</type>
        <joint name="j1"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
        <actuator name="m1"><mechanicalReduction>1</mechanicalReduction></actuator></transmission>
      <gazebo reference="arm"><material>Gazebo/Grey</material><selfCollide>true</selfCollide></gazebo>
      <gazebo><plugin name="ros_control" filename="libgazebo_ros_control.so"/></gazebo>
    </robot>"#;
    let arm = load_str(text).unwrap();
    assert_eq!(arm.dof(), 1);
    assert_eq!(arm.shape_count(), 2);
}

#[test]
fn a_tree_loads_whole_and_a_tip_selects_one_chain() {
    let text = r#"<robot name="y">
      <link name="base"/><link name="left"/><link name="right"/>
      <joint name="jl" type="revolute"><parent link="base"/><child link="left"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
      <joint name="jr" type="prismatic"><parent link="base"/><child link="right"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
    </robot>"#;
    // both branches, in URDF joint order
    let tree = load_str(text).unwrap();
    assert_eq!(tree.chain().link_names(), ["base", "left", "right"]);
    assert_eq!(tree.dof(), 2);
    assert_eq!(tree.chain().parent_link(1), 0);
    assert!(!tree.chain().is_serial());
    let opts = UrdfOptions {
        tip_link: Some("right".into()),
        ..Default::default()
    };
    let arm = load_arm_from_str(text, Path::new("."), &opts).unwrap();
    assert_eq!(arm.chain().dofs()[0].joint_name, "jr");
    let opts = UrdfOptions {
        tip_link: Some("nowhere".into()),
        ..Default::default()
    };
    assert!(matches!(
        load_arm_from_str(text, Path::new("."), &opts),
        Err(RobotError::KinematicTree(_))
    ));
}

#[test]
fn frozen_joints_make_kuka4_from_iiwa7() {
    let path = fixture("robots/iiwa_description/urdf/iiwa7.urdf");
    let full = load_arm(&path, &UrdfOptions::default()).unwrap();
    let mut opts = UrdfOptions::default();
    for j in ["iiwa_joint_5", "iiwa_joint_6", "iiwa_joint_7"] {
        opts.frozen.insert(j.into(), 0.3);
    }
    let k4 = load_arm(&path, &opts).unwrap();
    assert_eq!(k4.dof(), 4);
    let q4 = [0.1, -0.4, 0.7, 1.1];
    let q7 = [0.1, -0.4, 0.7, 1.1, 0.3, 0.3, 0.3];
    let a = k4.forward_kinematics(&q4, &Isometry3::identity()).unwrap();
    let b = full
        .forward_kinematics(&q7, &Isometry3::identity())
        .unwrap();
    for (x, y) in a.iter().zip(&b) {
        assert!((x.translation.vector - y.translation.vector).norm() < 1e-12);
        assert!(x.rotation.angle_to(&y.rotation) < 1e-12);
    }
    // freezing something that is not a movable joint of the chain is an error
    let mut bad = UrdfOptions::default();
    bad.frozen.insert("no_such_joint".into(), 0.0);
    assert!(matches!(
        load_arm(&path, &bad),
        Err(RobotError::FreezeJoint { .. })
    ));
    let mut out_of_range = UrdfOptions::default();
    out_of_range.frozen.insert("iiwa_joint_2".into(), 3.0);
    assert!(matches!(
        load_arm(&path, &out_of_range),
        Err(RobotError::FreezeJoint { .. })
    ));
}

#[test]
fn mimic_joints_follow_their_leader() {
    let text = r#"<robot name="gripper">
      <link name="a"/><link name="b"/><link name="c"/>
      <joint name="lead" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/><origin xyz="1 0 0"/>
        <limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
      <joint name="follow" type="revolute"><parent link="b"/><child link="c"/><axis xyz="0 0 1"/><origin xyz="1 0 0"/>
        <limit lower="-4" upper="4" effort="1" velocity="1"/><mimic joint="lead" multiplier="2" offset="0.1"/></joint>
    </robot>"#;
    let arm = load_str(text).unwrap();
    assert_eq!(arm.dof(), 1);
    let poses = arm
        .forward_kinematics(&[0.4], &Isometry3::identity())
        .unwrap();
    let total = poses[2].rotation.angle();
    assert!((total - (0.4 + 2.0 * 0.4 + 0.1)).abs() < 1e-12, "{total}");
    let bad = text.replace(r#"joint="lead""#, r#"joint="ghost""#);
    assert!(matches!(
        load_str(&bad),
        Err(RobotError::InvalidJoint { .. })
    ));
}

#[test]
fn malformed_urdfs_are_typed_errors() {
    // broken XML: the parser's own error is the source
    let e = load_str("<robot name='x'><link name='a'>").unwrap_err();
    assert!(matches!(e, RobotError::UrdfSyntax { .. }), "{e}");
    let cause = std::error::Error::source(&e).expect("the parser's error");
    assert!(e.to_string().ends_with(&cause.to_string()), "{e}");
    // a joint naming a missing link
    let missing = TWO_LINK.replace(r#"<child link="b"/>"#, r#"<child link="ghost"/>"#);
    match load_str(&missing) {
        Err(RobotError::MissingLink { joint, role, link }) => {
            assert_eq!(
                (joint.as_str(), role, link.as_str()),
                ("j", "child", "ghost")
            );
        }
        other => panic!("{other:?}"),
    }
    // unsupported joint type
    let floating = TWO_LINK.replace(r#"type="revolute""#, r#"type="floating""#);
    assert!(matches!(
        load_str(&floating),
        Err(RobotError::UnsupportedJoint { .. })
    ));
    // zero axis
    let zero_axis = TWO_LINK.replace(r#"<axis xyz="0 0 1"/>"#, r#"<axis xyz="0 0 0"/>"#);
    assert!(matches!(
        load_str(&zero_axis),
        Err(RobotError::InvalidJoint { .. })
    ));
    // inverted limits
    let inverted = TWO_LINK.replace(r#"lower="-1" upper="1""#, r#"lower="1" upper="-1""#);
    assert!(matches!(
        load_str(&inverted),
        Err(RobotError::InvalidJoint { .. })
    ));
    // negative radius
    let neg = TWO_LINK.replace(r#"<link name="b"/>"#, r#"<link name="b"><collision><geometry><sphere radius="-1"/></geometry></collision></link>"#);
    assert!(matches!(
        load_str(&neg),
        Err(RobotError::InvalidGeometry { .. })
    ));
    // a cycle / no root
    let cycle = r#"<robot name="c"><link name="a"/><link name="b"/>
      <joint name="j1" type="fixed"><parent link="a"/><child link="b"/></joint>
      <joint name="j2" type="fixed"><parent link="b"/><child link="a"/></joint></robot>"#;
    assert!(matches!(load_str(cycle), Err(RobotError::KinematicTree(_))));
    // a missing file
    assert!(matches!(
        load_arm("/no/such/file.urdf", &UrdfOptions::default()),
        Err(RobotError::Io { .. })
    ));
}

#[test]
fn wrong_configurations_are_typed_errors() {
    let arm = load_str(TWO_LINK).unwrap();
    let base = Isometry3::identity();
    assert!(matches!(
        arm.forward_kinematics(&[], &base),
        Err(RobotError::Dimension {
            expected: 1,
            got: 0
        })
    ));
    assert!(matches!(
        arm.forward_kinematics(&[0.0, 1.0], &base),
        Err(RobotError::Dimension { .. })
    ));
    assert!(matches!(
        arm.forward_kinematics(&[f64::NAN], &base),
        Err(RobotError::NonFinite { index: 0, .. })
    ));
    assert!(matches!(
        arm.forward_kinematics(&[f64::INFINITY], &base),
        Err(RobotError::NonFinite { .. })
    ));
}

fn write_cube_obj(path: &Path, half: f32) {
    let mut s = String::new();
    for x in [-half, half] {
        for y in [-half, half] {
            for z in [-half, half] {
                s += &format!("v {x} {y} {z}\n");
            }
        }
    }
    for f in [
        "1 2 4 3", "5 7 8 6", "1 5 6 2", "3 4 8 7", "1 3 7 5", "2 6 8 4",
    ] {
        s += &format!("f {f}\n");
    }
    std::fs::write(path, s).unwrap();
}

fn write_triangle_dae(path: &Path) {
    let dae = r##"<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="meter" meter="1"/><up_axis>Z_UP</up_axis></asset>
  <library_geometries>
    <geometry id="tet" name="tet"><mesh>
      <source id="tet-pos"><float_array id="tet-pos-array" count="12">0 0 0 1 0 0 0 1 0 0 0 1</float_array>
        <technique_common><accessor source="#tet-pos-array" count="4" stride="3">
          <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/></accessor></technique_common></source>
      <vertices id="tet-vtx"><input semantic="POSITION" source="#tet-pos"/></vertices>
      <triangles count="4"><input semantic="VERTEX" source="#tet-vtx" offset="0"/><p>0 2 1 0 1 3 0 3 2 1 2 3</p></triangles>
    </mesh></geometry>
  </library_geometries>
  <library_visual_scenes><visual_scene id="s"><node id="n"><instance_geometry url="#tet"/></node></visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>"##;
    std::fs::write(path, dae).unwrap();
}

fn mesh_urdf(filename: &str, scale: &str) -> String {
    format!(
        r#"<robot name="m"><link name="base"><collision><geometry><mesh filename="{filename}" scale="{scale}"/></geometry></collision></link></robot>"#
    )
}

fn mesh_of(arm: &dynaplan_robot::Arm) -> (f64, usize, MeshMode) {
    match &arm.link_shapes()[0][0].geometry {
        ShapeGeometry::Mesh {
            bounding_radius,
            vertex_count,
            mode,
            ..
        } => (*bounding_radius, *vertex_count, *mode),
        other => panic!("not a mesh: {other:?}"),
    }
}

#[test]
fn meshes_load_in_every_format_with_scale() {
    let dir = scratch_dir("formats");
    write_cube_obj(&dir.join("cube.obj"), 0.5);
    write_triangle_dae(&dir.join("tet.dae"));
    let opts = UrdfOptions::default();
    // OBJ, relative path, scaled ×2: the hull's bounding radius doubles
    let one = load_arm_from_str(&mesh_urdf("cube.obj", "1 1 1"), &dir, &opts).unwrap();
    let two = load_arm_from_str(&mesh_urdf("cube.obj", "2 2 2"), &dir, &opts).unwrap();
    let (r1, n1, _) = mesh_of(&one);
    let (r2, _, _) = mesh_of(&two);
    assert_eq!(n1, 8);
    assert!(
        (r1 - 0.75f64.sqrt()).abs() < 1e-4 && (r2 - 2.0 * r1).abs() < 1e-4,
        "{r1} {r2}"
    );
    // COLLADA through file://
    let uri = format!("file://{}", dir.join("tet.dae").display());
    let tet = load_arm_from_str(&mesh_urdf(&uri, "1 1 1"), &dir, &opts).unwrap();
    assert_eq!(mesh_of(&tet).1, 4);
    // STL through package:// with the fallback search (the shipped iiwa mesh variant)
    let mesh_arm = load_arm(
        fixture("robots/iiwa_description/urdf/iiwa7_mesh.urdf"),
        &opts,
    )
    .unwrap();
    assert_eq!(mesh_arm.shape_count(), 8);
    // exact triangle mesh option
    let tri = UrdfOptions {
        mesh_mode: MeshMode::TriMesh,
        ..Default::default()
    };
    let exact = load_arm_from_str(&mesh_urdf("cube.obj", "1 1 1"), &dir, &tri).unwrap();
    assert_eq!(mesh_of(&exact).2, MeshMode::TriMesh);
}

#[test]
fn package_uris_resolve_through_the_map() {
    let dir = scratch_dir("packages");
    let pkg = dir.join("somewhere/my_robot_description");
    std::fs::create_dir_all(pkg.join("meshes")).unwrap();
    write_cube_obj(&pkg.join("meshes/cube.obj"), 0.1);
    let text = mesh_urdf("package://my_robot_description/meshes/cube.obj", "1 1 1");
    // not above the URDF's directory: unknown without a map
    let err = load_arm_from_str(&text, &dir, &UrdfOptions::default()).unwrap_err();
    assert!(matches!(err, RobotError::UnknownPackage { .. }), "{err}");
    let mut opts = UrdfOptions::default();
    opts.packages.insert("my_robot_description", &pkg);
    assert!(load_arm_from_str(&text, &dir, &opts).is_ok());
}

#[test]
fn missing_and_corrupt_meshes_name_the_path() {
    let dir = scratch_dir("missing");
    let err = load_arm_from_str(
        &mesh_urdf("meshes/nothere.stl", "1 1 1"),
        &dir,
        &UrdfOptions::default(),
    )
    .unwrap_err();
    match &err {
        RobotError::MissingMesh { link, resolved, .. } => {
            assert_eq!(link, "base");
            assert_eq!(resolved, &dir.join("meshes/nothere.stl"));
        }
        other => panic!("{other:?}"),
    }
    assert!(err.to_string().contains("nothere.stl"));
    std::fs::write(dir.join("junk.stl"), b"solid junk\nthis is not an stl\n").unwrap();
    let err = load_arm_from_str(
        &mesh_urdf("junk.stl", "1 1 1"),
        &dir,
        &UrdfOptions::default(),
    )
    .unwrap_err();
    assert!(matches!(err, RobotError::MeshLoad { .. }), "{err}");
    // the loader's own error is the source
    assert!(std::error::Error::source(&err).is_some(), "{err}");
}

#[test]
fn deeply_nested_xml_is_an_error_not_a_stack_overflow() {
    let deep = |n: usize| {
        format!(
            "<robot name='r'><link name='a'>{}{}</link></robot>",
            "<x>".repeat(n),
            "</x>".repeat(n)
        )
    };
    for n in [100, 20_000] {
        match load_str(&deep(n)) {
            Err(RobotError::UrdfSyntax { source, .. }) => {
                assert!(source.to_string().contains("nested more than"), "{source}")
            }
            other => panic!("{n} levels: {other:?}"),
        }
    }
    // comments, CDATA and self-closing elements do not count as nesting; shipped URDFs load
    let commented = TWO_LINK.replace(
        "<robot",
        &format!("{}<!-- <a><b><c> --><robot", "<?xml version='1.0'?>"),
    );
    assert!(load_str(&commented).is_ok());
    for urdf in [
        "robots/kuka_iiwa/model.urdf",
        "robots/iiwa_description/urdf/iiwa7_mesh.urdf",
        "robots/planar_2dof/planar_2dof.urdf",
    ] {
        load_arm(fixture(urdf), &UrdfOptions::default()).unwrap();
    }
}

#[test]
fn a_revolute_joint_without_a_limit_is_an_error_not_a_joint_that_cannot_move() {
    let no_limit = TWO_LINK.replace(
        r#"<limit lower="-1" upper="1" effort="1" velocity="1"/>"#,
        "",
    );
    match load_str(&no_limit) {
        Err(RobotError::InvalidJoint { joint, reason }) => {
            assert_eq!(joint, "j");
            assert!(reason.contains("needs a <limit>"), "{reason}");
        }
        other => panic!("{other:?}"),
    }
    // frozen, the joint needs no range
    let mut options = UrdfOptions::default();
    options.frozen.insert("j".into(), 0.0);
    assert!(load_arm_from_str(&no_limit, Path::new("."), &options).is_ok());
}

#[test]
fn offsets_and_sizes_beyond_the_extent_limit_are_refused() {
    let far = TWO_LINK.replace(r#"xyz="0 0 1""#, r#"xyz="0 0 1e20""#);
    assert!(
        matches!(load_str(&far), Err(RobotError::InvalidJoint { ref reason, .. }) if reason.contains("beyond 100 m")),
        "{:?}",
        load_str(&far)
    );
    let huge_box = TWO_LINK.replace(
        r#"<link name="b"/>"#,
        r#"<link name="b"><collision><geometry><box size="1e39 1 1"/></geometry></collision></link>"#,
    );
    match load_str(&huge_box) {
        Err(RobotError::InvalidGeometry { reason, .. }) => {
            assert!(reason.contains("beyond the limit"), "{reason}")
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn dev_zero_as_a_urdf_is_refused_without_reading_it_all() {
    let zero = Path::new("/dev/zero");
    if !zero.exists() {
        return;
    }
    match load_arm(zero, &UrdfOptions::default()) {
        Err(RobotError::Io { source, .. }) => {
            assert!(
                source.to_string().contains("larger than the limit"),
                "{source}"
            )
        }
        other => panic!("{other:?}"),
    }
}
