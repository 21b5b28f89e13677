<!-- Scene of the soft arm: options, look, lights and cameras.
     World frame: x horizontal, y up (the analysis' frame), z the normal of the motion plane;
     gravity is set by the builder along -y. -->
<mujoco model="softarm">
  <compiler angle="radian" autolimits="true"/>
  <!-- discrete: implicit in position, required by 1D flex elasticity in MuJoCo 4.
       diagexact: exact constraint diagonal, so the inextensible edges do not creep under the tip load.
       refsafe off: equality rows may be stiffer than the timestep (rigid-limit behaviour). -->
  <option timestep="0.002" gravity="0 -9.81 0" integrator="discrete" solver="Newton" iterations="100"
          tolerance="1e-8">
    <flag refsafe="disable" diagexact="enable" filterparent="disable"/>
  </option>
  <visual>
    <global offwidth="1280" offheight="960" azimuth="90" elevation="0"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.6 0.6 0.6"/>
  </visual>
  <asset>
    <texture name="grid_texture" type="2d" builtin="checker" rgb1="0.93 0.93 0.93" rgb2="0.85 0.85 0.85"
             width="256" height="256"/>
    <material name="backdrop_material" texture="grid_texture" texrepeat="8 8" reflectance="0"/>
    <material name="rod_material" rgba="0.15 0.45 0.85 1"/>
    <material name="clamp_material" rgba="0.25 0.25 0.25 1"/>
    <material name="sleeve_material" rgba="0.6 0.6 0.6 0.5"/>
    <material name="tip_material" rgba="0.85 0.25 0.2 1"/>
  </asset>
  <worldbody>
    <light name="key_light" pos="0.5 1.5 2" dir="-0.2 -0.6 -1" directional="true"/>
    <!-- Backdrop behind the motion plane; it never collides. -->
    <geom name="backdrop" type="plane" size="3 3 0.1" pos="0 0 -0.05" material="backdrop_material"
          contype="0" conaffinity="0"/>
    <!-- Side view of the motion plane (looks along -z, y up); the builder scales its distance with l. -->
    <camera name="side" mode="fixed" pos="0 0 2.5" fovy="45"/>
  </worldbody>
</mujoco>
