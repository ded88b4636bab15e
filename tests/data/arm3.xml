<!-- A 3-joint test arm: a fixed root body with a pose, joint classes with armature,
     damping and friction loss, inertials with orientations, a site (tests/test_mjcf.py). -->
<mujoco model="arm3">
  <compiler angle="radian"/>
  <default>
    <default class="arm">
      <joint axis="0 0 1" armature="0.1" damping="1.5" frictionloss="0.25" range="-2 2"/>
      <default class="wrist"><joint axis="0 1 0" armature="0.02" damping="0.5"/></default>
    </default>
  </default>
  <worldbody>
    <body name="base" pos="0.1 -0.2 0.3" quat="0.9238795 0 0.3826834 0">
      <inertial pos="0 0 0" mass="3" diaginertia="0.1 0.1 0.1"/>
      <body name="link1" pos="0 0 0.2" childclass="arm">
        <joint name="j1"/>
        <inertial pos="0.1 0 0.02" mass="2" diaginertia="0.01 0.02 0.03"/>
        <body name="link2" pos="0.3 0 0" quat="0.7071068 0.7071068 0 0">
          <joint name="j2" pos="0.01 0.02 0"/>
          <inertial pos="0.1 0.05 0" quat="0.9 0.1 0.2 0.3" mass="1.5"
                    diaginertia="0.01 0.02 0.025"/>
          <body name="link3" pos="0.25 0 0" euler="0.1 0.2 0.3">
            <joint name="j3" class="wrist"/>
            <inertial pos="0.05 0 0" mass="0.5" fullinertia="0.002 0.003 0.004 0.0001 0 0.0002"/>
            <site name="tool" pos="0.1 0 0" xyaxes="0 1 0 -1 0 0"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
