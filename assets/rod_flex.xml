<!-- Rod part for MuJoCo >= 4: a 1D flexcomp discrete elastic rod with a box (strip) section and
     inextensible edges.  The builder fills in the points (straight along the carriage's +x),
     element list, mass, Young's modulus, section half-sizes and Rayleigh stiffness damping, and
     inserts the flexcomp into the body "carriage".  Points 0 and 1 are pinned: the first edge is
     clamped, and the builder puts the clamp point at its midpoint so that the bending length is l. -->
<mujoco model="softarm_rod_flex">
  <worldbody>
    <body name="rod_holder">
      <flexcomp name="rod" type="direct" dim="1" material="rod_material">
        <edge equality="true" solref="0.0005 1" solimp="0.9999 0.9999 0.001 0.5 2"/>
        <elasticity section="box"/>
        <contact contype="0" conaffinity="0" condim="1" selfcollide="none" solref="0.0002 1" solimp="0.9999 0.9999 0.0001 0.5 2"/>
        <pin id="0 1"/>
      </flexcomp>
    </body>
  </worldbody>
</mujoco>
