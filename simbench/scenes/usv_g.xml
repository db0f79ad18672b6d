<!-- USV-G (paper Table I) as a free-floating box hull: the template usv_g.py fills in.

Body frame (docs/DESIGN.md, "Frames and units"): x forward, y left, z up, origin at the centre of the
waterplane at rest (the keel is at z = -draft). SI units. The values below are the defaults
(Hull(), Mount()); usv_g.build_model rewrites sizes, inertia, sites and the time step.
No contacts: the water acts through the passive-force callback of simbench.scenes.floating.
-->
<mujoco model="usv_g">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.001" gravity="0 0 -9.80665" integrator="Euler"/>
  <worldbody>
    <body name="hull" pos="0 0 0">
      <!-- armature carries the heave / roll / pitch added mass (set per dof after compile) -->
      <joint name="hull_free" type="free" armature="0"/>
      <inertial pos="0 0 0.05" mass="27.716" diaginertia="0.746715 1.675201 2.177554"/>
      <geom name="hull" type="box" size="0.41 0.26 0.115" pos="0 0 0.05" contype="0"
            conaffinity="0" rgba="0.85 0.85 0.8 1"/>
      <site name="imu" pos="0.41 0 0.085" size="0.005"/>
      <site name="cam" pos="0.41 0 0.085" size="0.005" quat="0.353553 -0.612372 0.612372 -0.353553"/>
    </body>
  </worldbody>
  <sensor>
    <accelerometer name="imu_accelerometer" site="imu"/>
    <gyro name="imu_gyro" site="imu"/>
    <framepos name="imu_pos" objtype="site" objname="imu"/>
    <framequat name="imu_quat" objtype="site" objname="imu"/>
    <velocimeter name="imu_velocimeter" site="imu"/>
    <framelinvel name="imu_linvel" objtype="site" objname="imu"/>
    <framelinacc name="imu_linacc" objtype="site" objname="imu"/>
    <framepos name="cam_pos" objtype="site" objname="cam"/>
    <framequat name="cam_quat" objtype="site" objname="cam"/>
    <framepos name="body_pos" objtype="xbody" objname="hull"/>
    <framequat name="body_quat" objtype="xbody" objname="hull"/>
    <framelinvel name="body_linvel" objtype="xbody" objname="hull"/>
    <frameangvel name="body_angvel" objtype="xbody" objname="hull"/>
  </sensor>
</mujoco>
