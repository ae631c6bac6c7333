<?xml version="1.0"?>
<!-- Rigid box payload. The scenario overrides mass and the diagonal inertia (payload.mass_kg,
     payload.inertia_kgm2); the values here are the paper's reference model m0' = 1 kg,
     J0' = diag(1/8, 1/8, 1/6). The box has no collision shape: nothing inside the system collides. -->
<robot name="payload">
  <link name="base">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.125" ixy="0" ixz="0" iyy="0.125" iyz="0" izz="0.1666667"/>
    </inertial>
    <visual>
      <geometry><box size="1.0 1.0 0.2"/></geometry>
    </visual>
  </link>
</robot>
