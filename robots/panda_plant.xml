<mujoco model="panda_plant">
  <!-- Written by benchmarks/make_panda_plant.py (see robots/README.md). -->
  <compiler angle="radian" autolimits="true"/>
  <default>
    <default class="panda">
      <joint armature="0.1" damping="1"/>
      <general gaintype="fixed" biastype="affine"/>
    </default>
  </default>
  <worldbody>
    <body name="link0" childclass="panda">
      <inertial pos="-0.03802848722691232 0.0001159906908059205 0.052542500297210026" mass="0.5656341450002389" fullinertia="0.002970785126557982 0.0036592527908079274 0.004041210878508238 7.818729210544855e-07 0.00014146595840752293 7.761671273987155e-06"/>
      <body name="link1" pos="0 0 0.333" quat="1.0 0 0 0">
        <joint name="joint1" axis="0 0 1" range="-2.8973 2.8973"/>
        <inertial pos="-0.012667781560361076 0.011780010827462505 -0.034805309422610065" mass="5.178520159608288" fullinertia="0.8612554067472802 0.865222689284012 0.011163492249193102 -0.0001702013187054778 0.00829211028973738 0.02347186387241226"/>
        <body name="link2" pos="0 0 0" quat="0.7071067811865476 -0.7071067811865475 0 0">
          <joint name="joint2" axis="0 0 1" range="-1.7628 1.7628"/>
          <inertial pos="0.014577150986211306 -0.04748203454783517 0.01561259875174542" mass="0.7292771192774365" fullinertia="0.007531696610651337 0.02659080529080747 0.024590109695287805 -0.0037128748049242016 0.009699826305654208 0.0006659525764755766"/>
          <body name="link3" pos="0 -0.316 0" quat="0.7071067811865476 0.7071067811865475 0 0">
            <joint name="joint3" axis="0 0 1" range="-2.8973 2.8973"/>
            <inertial pos="0.020813976478851942 0.034382905789556446 -0.0794601868876448" mass="3.4262887598292173" fullinertia="0.026988373870279816 0.026200651342032297 0.007848238252916879 -0.0034501811931798025 -0.008258404721167198 -0.009279472837359247"/>
            <body name="link4" pos="0.0825 0 0" quat="0.7071067811865476 0.7071067811865475 0 0">
              <joint name="joint4" axis="0 0 1" range="-3.0718 -0.0698"/>
              <inertial pos="-0.04453780661672362 0.09927648332815843 0.009621226634770993" mass="3.8948771195963894" fullinertia="0.02491051687882991 0.0188392227600233 0.027290471881758385 0.007511793199526475 -0.0012834413214172992 0.008325988332107268"/>
              <body name="link5" pos="-0.0825 0.384 0" quat="0.7071067811865476 -0.7071067811865475 0 0">
                <joint name="joint5" axis="0 0 1" range="-2.8973 2.8973"/>
                <inertial pos="-0.02866720790510028 0.03968349696750703 -0.04022875831604056" mass="1.3846078608723447" fullinertia="0.04051971639625437 0.0335952662821233 0.009833289075655754 -0.002413014138537526 -0.004601482322756727 0.00026102042405531104"/>
                <body name="link6" pos="0 0 0" quat="0.7071067811865476 0.7071067811865475 0 0">
                  <joint name="joint6" axis="0 0 1" range="-0.0175 3.7525"/>
                  <inertial pos="0.05244669249917498 0.001108308810173467 -0.0175708119471365" mass="2.081403183930129" fullinertia="0.002079177566949113 0.004609337640782299 0.005751614929345484 0.00011539223767691104 -0.001225910194769385 0.00036099773438373086"/>
                  <body name="link7" pos="0.088 0 0" quat="0.7071067811865476 0.7071067811865475 0 0">
                    <joint name="joint7" axis="0 0 1" range="-2.8973 2.8973"/>
                    <inertial pos="-0.0008782638018552131 -0.018422637586711973 0.07443013471333357" mass="0.8354227036357306" fullinertia="0.010177697124157016 0.008153704782991563 0.003915437172644298 -0.0003480388597906043 -0.0009725571876391653 -0.000602562605385135"/>
                    <body name="hand" pos="0 0 0.107" quat="0.9238795325112867 0 0 -0.38268343236508984">
                      <inertial pos="-0.021895804075098606 0.012114438710660102 0.030079148493329735" mass="0.5949682853563326" fullinertia="0.0008589320621975211 0.0021473301554938025 0.0014601845057357857 0 0 0"/>
                      <site name="tcp" pos="0 0 0.1034"/>
                      <body name="left_finger" pos="0 0 0.0584">
                        <inertial pos="0.01260830240305771 -0.007575349607327921 -0.006691853541086283" mass="0.012375093756772265" fullinertia="2.9530204426470436e-06 2.9530204426470436e-06 9.325327713622245e-07 0 0 0"/>
                      </body>
                      <body name="right_finger" pos="0 0 0.0584">
                        <inertial pos="0.008729424884197177 0.013092545380496225 0.007496246907642178" mass="0.011421314609313062" fullinertia="1.7994277663134628e-06 1.7994277663134628e-06 5.68240347256883e-07 0 0 0"/>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <general name="actuator1" joint="joint1" class="panda" gainprm="4500.0" biasprm="0 -4500.0 -450.0" ctrlrange="-2.8973 2.8973" forcerange="-87.0 87.0"/>
    <general name="actuator2" joint="joint2" class="panda" gainprm="4500.0" biasprm="0 -4500.0 -450.0" ctrlrange="-1.7628 1.7628" forcerange="-87.0 87.0"/>
    <general name="actuator3" joint="joint3" class="panda" gainprm="4500.0" biasprm="0 -4500.0 -450.0" ctrlrange="-2.8973 2.8973" forcerange="-87.0 87.0"/>
    <general name="actuator4" joint="joint4" class="panda" gainprm="4500.0" biasprm="0 -4500.0 -450.0" ctrlrange="-3.0718 -0.0698" forcerange="-87.0 87.0"/>
    <general name="actuator5" joint="joint5" class="panda" gainprm="2000.0" biasprm="0 -2000.0 -200.0" ctrlrange="-2.8973 2.8973" forcerange="-12.0 12.0"/>
    <general name="actuator6" joint="joint6" class="panda" gainprm="2000.0" biasprm="0 -2000.0 -200.0" ctrlrange="-0.0175 3.7525" forcerange="-12.0 12.0"/>
    <general name="actuator7" joint="joint7" class="panda" gainprm="2000.0" biasprm="0 -2000.0 -200.0" ctrlrange="-2.8973 2.8973" forcerange="-12.0 12.0"/>
  </actuator>
</mujoco>
