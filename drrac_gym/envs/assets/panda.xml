<mujoco model="panda">
  <!-- Franka Emika Panda, written by hand from published data (drrac_gym.robots.panda.params
       holds the same numbers; tests/robots/test_panda.py checks the compiled model against
       them, and against an independent modified-DH kinematics and Newton-Euler dynamics).

       Kinematics: Franka's modified (Craig) DH table (Franka Control Interface documentation,
       "Denavit-Hartenberg parameters"), rows (a_{i-1}, d_i, alpha_{i-1}) in m, rad:
         (0, 0.333, 0), (0, 0, -pi/2), (0, 0.316, pi/2), (0.0825, 0, pi/2),
         (-0.0825, 0.384, -pi/2), (0, 0, pi/2), (0.088, 0, pi/2); flange 0.107 m along z7.
       Body link<i> *is* DH frame i: relative to frame i-1 it sits at Rx(alpha_{i-1})
       Tx(a_{i-1}), i.e. pos = (a, -d sin(alpha), d cos(alpha)) and quat = Rx(alpha); its hinge
       j<i> turns it about its own z axis through its origin, so qpos = 0 is the DH zero and the
       joint signs are Franka's. The world frame is Franka's frame 0 (the base).
       Site "ee" is the end-effector (the flange; drrac_gym.robots.panda moves it by ee_offset
       along the flange z axis in the compiled model), "flange" stays at the flange.

       Limits (Franka Control Interface documentation, "Limits for Panda"): joint ranges below
       (rad); joint velocity limits 2.175 (joints 1-4) and 2.61 rad/s (5-7), not enforced by
       MuJoCo (drrac_gym.robots.panda.params.VELOCITY_LIMIT); motor torque limits 87 N m
       (joints 1-4) and 12 N m (5-7) as the motors' ctrlrange (gear 1: ctrl is the joint
       torque; the v1 envs let MuJoCo clamp it there).

       Inertia: C. Gaz, M. Cognetti, A. Oliva, P. Robuffo Giordano, A. De Luca, "Dynamic
       identification of the Franka Emika Panda robot with retrieval of feasible parameters
       using penalty-based optimization", IEEE RA-L 4(4):4147-4154, 2019, supplementary
       material Tables VIII-IX (github.com/marcocognetti/FrankaEmikaPandaDynModel,
       matlab/ConvertDynPars2VREP/DynPars2VREP.m): mass (kg), centre of mass in the DH link
       frame (m), inertia about the centre of mass, axes of the link frame (fullinertia: Ixx
       Iyy Izz Ixy Ixz Iyz, kg m^2). The paper's identified friction (a sigmoid per joint) is
       left out: no friction, no damping, no armature. Geoms are massless capsules (visual
       only) and contacts are disabled. -->
  <compiler angle="radian" inertiafromgeom="false" autolimits="false"/>
  <option timestep="0.001" integrator="Euler" gravity="0 0 -9.81">
    <flag contact="disable"/>
  </option>
  <statistic center="0 0 0.45" extent="1.3"/>
  <visual>
    <global offwidth="1280" offheight="960" azimuth="140" elevation="-25"/>
    <headlight ambient="0.3 0.3 0.3" diffuse="0.55 0.55 0.55"/>
    <quality shadowsize="1024"/>
  </visual>
  <asset>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.8 0.85 0.9" rgb2="0.4 0.43 0.47" width="32" height="512"/>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.42 0.44 0.47" rgb2="0.37 0.39 0.42" width="256" height="256"/>
    <material name="floor" texture="grid" texrepeat="8 8"/>
  </asset>
  <default>
    <default class="visual">
      <geom contype="0" conaffinity="0" group="1" mass="0" density="0" type="capsule" rgba="0.92 0.92 0.92 1"/>
    </default>
    <default class="dark">
      <geom contype="0" conaffinity="0" group="1" mass="0" density="0" type="cylinder" rgba="0.25 0.25 0.28 1"/>
    </default>
  </default>
  <worldbody>
    <light name="top" pos="0 0 3" dir="0 0 -1" directional="true"/>
    <geom name="floor" class="visual" type="plane" size="2 2 0.05" material="floor"/>
    <camera name="three_quarter" pos="1.7 -1.4 1.3" xyaxes="0.635707 0.77193 0 -0.277953 0.228903 0.932923" fovy="45"/>
    <camera name="front" pos="0 -2.2 0.6" xyaxes="1 0 0 0 0.0680239 0.997684" fovy="45"/>
    <site name="base_frame" pos="0 0 0" size="0.01" rgba="0.2 0.8 0.2 1"/>
    <geom name="link0" class="visual" size="0.07" fromto="0 0 0 0 0 0.19"/>
    <body name="link1" pos="0 0 0.333" quat="1 0 0 0">
      <joint name="j1" type="hinge" pos="0 0 0" axis="0 0 1" limited="true" range="-2.8973 2.8973" damping="0" frictionloss="0" armature="0"/>
      <inertial pos="3.875e-03 2.081e-03 0" mass="4.970684" fullinertia="7.0337e-01 7.0661e-01 9.1170e-03 -1.3900e-04 6.7720e-03 1.9169e-02"/>
      <geom class="visual" size="0.06" fromto="0 0 -0.14 0 0 0"/>
      <geom class="dark" size="0.062" fromto="0 0.07 0 0 -0.07 0"/>
      <body name="link2" pos="0 0 0" quat="0.7071067811865476 -0.7071067811865476 0 0">
        <joint name="j2" type="hinge" pos="0 0 0" axis="0 0 1" limited="true" range="-1.7628 1.7628" damping="0" frictionloss="0" armature="0"/>
        <inertial pos="-3.141e-03 -2.872e-02 3.495e-03" mass="0.646926" fullinertia="7.9620e-03 2.8110e-02 2.5995e-02 -3.9250e-03 1.0254e-02 7.0400e-04"/>
        <geom class="visual" size="0.06" fromto="0 0 0 0 -0.2 0"/>
        <body name="link3" pos="0 -0.316 0" quat="0.7071067811865476 0.7071067811865476 0 0">
          <joint name="j3" type="hinge" pos="0 0 0" axis="0 0 1" limited="true" range="-2.8973 2.8973" damping="0" frictionloss="0" armature="0"/>
          <inertial pos="2.7518e-02 3.9252e-02 -6.6502e-02" mass="3.228604" fullinertia="3.7242e-02 3.6155e-02 1.0830e-02 -4.7610e-03 -1.1396e-02 -1.2805e-02"/>
          <geom class="visual" size="0.055" fromto="0 0 -0.12 0 0 0"/>
          <geom class="visual" size="0.05" fromto="0 0 0 0.0825 0 0"/>
          <body name="link4" pos="0.0825 0 0" quat="0.7071067811865476 0.7071067811865476 0 0">
            <joint name="j4" type="hinge" pos="0 0 0" axis="0 0 1" limited="true" range="-3.0718 -0.0698" damping="0" frictionloss="0" armature="0"/>
            <inertial pos="-5.317e-02 1.04419e-01 2.7454e-02" mass="3.587895" fullinertia="2.5853e-02 1.9552e-02 2.8323e-02 7.7960e-03 -1.3320e-03 8.6410e-03"/>
            <geom class="dark" size="0.056" fromto="0 0 -0.06 0 0 0.06"/>
            <geom class="visual" size="0.05" fromto="0 0 0 -0.0825 0.384 0"/>
            <body name="link5" pos="-0.0825 0.384 0" quat="0.7071067811865476 -0.7071067811865476 0 0">
              <joint name="j5" type="hinge" pos="0 0 0" axis="0 0 1" limited="true" range="-2.8973 2.8973" damping="0" frictionloss="0" armature="0"/>
              <inertial pos="-1.1953e-02 4.1065e-02 -3.8437e-02" mass="1.225946" fullinertia="3.5549e-02 2.9474e-02 8.6270e-03 -2.1170e-03 -4.0370e-03 2.2900e-04"/>
              <geom class="visual" size="0.045" fromto="0 0 -0.2 0 0 0"/>
              <body name="link6" pos="0 0 0" quat="0.7071067811865476 0.7071067811865476 0 0">
                <joint name="j6" type="hinge" pos="0 0 0" axis="0 0 1" limited="true" range="-0.0175 3.7525" damping="0" frictionloss="0" armature="0"/>
                <inertial pos="6.0149e-02 -1.4117e-02 -1.0517e-02" mass="1.666555" fullinertia="1.9640e-03 4.3540e-03 5.4330e-03 1.0900e-04 -1.1580e-03 3.4100e-04"/>
                <geom class="dark" size="0.045" fromto="0 0 -0.05 0 0 0.05"/>
                <geom class="visual" size="0.04" fromto="0 0 0 0.088 0 0"/>
                <body name="link7" pos="0.088 0 0" quat="0.7071067811865476 0.7071067811865476 0 0">
                  <joint name="j7" type="hinge" pos="0 0 0" axis="0 0 1" limited="true" range="-2.8973 2.8973" damping="0" frictionloss="0" armature="0"/>
                  <inertial pos="1.0517e-02 -4.252e-03 6.1597e-02" mass="7.35522e-01" fullinertia="1.2516e-02 1.0027e-02 4.8150e-03 -4.2800e-04 -1.1960e-03 -7.4100e-04"/>
                  <geom class="dark" size="0.04" fromto="0 0 -0.02 0 0 0.107"/>
                  <site name="flange" pos="0 0 0.107" size="0.008" rgba="0.9 0.6 0.1 1"/>
                  <site name="ee" pos="0 0 0.107" size="0.012" rgba="0.1 0.6 0.9 1"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="a1" joint="j1" gear="1" ctrllimited="true" ctrlrange="-87 87"/>
    <motor name="a2" joint="j2" gear="1" ctrllimited="true" ctrlrange="-87 87"/>
    <motor name="a3" joint="j3" gear="1" ctrllimited="true" ctrlrange="-87 87"/>
    <motor name="a4" joint="j4" gear="1" ctrllimited="true" ctrlrange="-87 87"/>
    <motor name="a5" joint="j5" gear="1" ctrllimited="true" ctrlrange="-12 12"/>
    <motor name="a6" joint="j6" gear="1" ctrllimited="true" ctrlrange="-12 12"/>
    <motor name="a7" joint="j7" gear="1" ctrllimited="true" ctrlrange="-12 12"/>
  </actuator>
</mujoco>
