<!-- The soft arm: rotating clamp (hinge about z) carrying a sleeve; the rod's root rides the
     sleeve on a slide joint; the tip mass is a free body attached to the rod end by a releasable
     equality.  Sizes, gains and masses here are placeholders that softarm_env.models.builder
     sets from ArmParams; the rod itself (a flexcomp or a cable) is inserted into "carriage".

     Frames: the clamp angle alpha (hinge qpos) is measured from the downward vertical, ccw.
     In the sleeve body the rod axis is local +x (outward), so at alpha = 0 it points to -y. -->
<mujoco model="softarm_arm">
  <worldbody>
    <body name="clamp" pos="0 0 0">
      <!-- Inertia centred on the axis: the hinge torque then equals the moment about the clamp. -->
      <inertial pos="0 0 0" mass="0.05" diaginertia="1e-5 1e-5 1e-5"/>
      <joint name="clamp_hinge" type="hinge" axis="0 0 1" damping="0"/>
      <geom name="clamp_hub" type="cylinder" size="0.012 0.02" contype="0" conaffinity="0" mass="0"
            material="clamp_material"/>
      <body name="sleeve" quat="0.70710678 0 0 -0.70710678">
        <site name="exit_site" pos="0 0 0" size="0.004"/>
        <!-- Frictionless channel (condim 1) behind the exit: keeps the inner rod straight. -->
        <geom name="channel_upper" type="box" size="0.4 0.002 0.02" pos="-0.4 0.004 0" condim="1"
              contype="0" conaffinity="0" mass="0" material="sleeve_material"/>
        <geom name="channel_lower" type="box" size="0.4 0.002 0.02" pos="-0.4 -0.004 0" condim="1"
              contype="0" conaffinity="0" mass="0" material="sleeve_material"/>
        <body name="carriage" pos="0 0 0" gravcomp="1">
          <inertial pos="0 0 0" mass="0.01" diaginertia="1e-6 1e-6 1e-6"/>
          <!-- The carriage weight is compensated: it would load the feed motor along the sleeve. -->
          <!-- qpos of this joint is the outer length l (builder sets ref and the body pos). -->
          <joint name="sleeve_slide" type="slide" axis="1 0 0" damping="0"/>
          <site name="root_site" pos="0 0 0" size="0.003"/>
        </body>
      </body>
    </body>
    <body name="tip" pos="0 -0.345 0">
      <freejoint name="tip_free"/>
      <geom name="tip_mass_geom" type="sphere" size="0.015" contype="0" conaffinity="0" mass="0.1"
            material="tip_material"/>
      <site name="tip_site" pos="0 0 0" size="0.003"/>
      <!-- Tracking view of the motion plane, centred on the tip mass. -->
      <camera name="track" mode="track" pos="0 0 1.0" fovy="45"/>
    </body>
  </worldbody>
  <equality>
    <!-- Tip mass attached to the rod end; deactivate to release it (throws). -->
    <connect name="tip_weld" body1="tip" body2="world" anchor="0 0 0" solref="0.0005 1"
             solimp="0.9999 0.9999 0.001 0.5 2"/>
    <!-- Locks the slide at the reference outer length (Part I). -->
    <joint name="slide_lock" joint1="sleeve_slide" polycoef="0.345 1 0 0 0" solref="0.0005 1"
           solimp="0.9999 0.9999 0.001 0.5 2"/>
  </equality>
  <actuator>
    <!-- Clamp motor: position or velocity servo (gains set by the builder), torque-limited. -->
    <general name="clamp_motor" joint="clamp_hinge" gainprm="1" biasprm="0 0 0" biastype="affine" forcelimited="true"
             forcerange="-100 100"/>
    <!-- Feed motor on the slide: position or velocity servo, force-limited. -->
    <general name="feed_motor" joint="sleeve_slide" gainprm="0" biasprm="0 0 0" biastype="affine" forcelimited="true"
             forcerange="-100 100"/>
  </actuator>
  <sensor>
    <jointactuatorfrc name="clamp_torque" joint="clamp_hinge"/>
    <jointactuatorfrc name="feed_force" joint="sleeve_slide"/>
    <jointpos name="clamp_angle" joint="clamp_hinge"/>
    <jointpos name="outer_length" joint="sleeve_slide"/>
    <framepos name="tip_pos" objtype="site" objname="tip_site"/>
    <framelinvel name="tip_vel" objtype="site" objname="tip_site"/>
  </sensor>
</mujoco>
