<!-- Rod part for MuJoCo 3.x: the composite cable with the elasticity.cable plugin (discrete
     elastic rod on ball-jointed bodies).  The builder fills in the vertex count and length, the
     Young's modulus, the strip section (box geom) and the joint damping/armature, and inserts the
     composite into the body "carriage".  initial="none" clamps the first element to the
     carriage; the builder puts the clamp point at its midpoint so that the bending length is l. -->
<mujoco model="softarm_rod_cable">
  <extension>
    <plugin plugin="mujoco.elasticity.cable"/>
  </extension>
  <worldbody>
    <body name="rod_holder">
      <composite prefix="rod" type="cable" curve="s" count="10 1 1" size="1" initial="none">
        <plugin plugin="mujoco.elasticity.cable">
          <config key="twist" value="1e9"/>
          <config key="bend" value="1e9"/>
          <config key="vmax" value="0"/>
        </plugin>
        <joint kind="main" damping="0" armature="0"/>
        <geom type="box" size="0.001 0.01" material="rod_material" contype="0" conaffinity="0" condim="1"/>
      </composite>
    </body>
  </worldbody>
</mujoco>
