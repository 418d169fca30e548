<mujoco model="thesis-stewart">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.001" integrator="implicitfast" solver="Newton" iterations="50" tolerance="1e-10">
    <flag contact="disable"/>
  </option>
  <default><geom contype="0" conaffinity="0"/></default>
  <visual><global offwidth="1280" offheight="800"/></visual>
  <worldbody>
    <light pos="0 0 1.5" dir="0 0 -1"/>
    <geom name="base" type="cylinder" size="0.1527 0.005" pos="0 0 -0.005" rgba="0.3 0.3 0.35 1" mass="0"/>
    <body name="platform" pos="0 0 0.26" quat="1 0 0 0">
      <freejoint name="platform"/>
      <inertial pos="0 0 0" mass="0.145" diaginertia="0.000296223 0.000296223 0.000588962"/>
      <geom name="platform" type="cylinder" size="0.1024 0.003" mass="0" rgba="0.7 0.7 0.75 1"/>
      <site name="pj0" pos="0.067549981 -0.063 0" size="0.004"/>
      <site name="pj1" pos="0.067549981 0.063 0" size="0.004"/>
      <site name="pj2" pos="0.02078461 0.09 0" size="0.004"/>
      <site name="pj3" pos="-0.088334591 0.027 0" size="0.004"/>
      <site name="pj4" pos="-0.088334591 -0.027 0" size="0.004"/>
      <site name="pj5" pos="0.02078461 -0.09 0" size="0.004"/>
      <body name="sensor" pos="0 0 0.011">
        <geom name="sensor" type="cylinder" size="0.04 0.011" mass="0.226" rgba="0.2 0.2 0.2 1"/>
      </body>
      <body name="handle" pos="0 0 0.022">
        <site name="ft" size="0.006"/>
        <inertial pos="0 0 0.035" mass="0.05" diaginertia="2.22166667e-05 2.22166667e-05 3.6e-06"/>
        <geom name="handle" type="capsule" fromto="0 0 0.004 0 0 0.07" size="0.012" mass="0" rgba="0.9 0.5 0.1 1"/>
      </body>
    </body>
    <body name="housing0" pos="0.129903811 -0.027 0" quat="0.990891019 0.0673331067 -0.116624364 0">
      <joint name="u0x" type="hinge" axis="1 0 0"/>
      <joint name="u0y" type="hinge" axis="0 1 0"/>
      <inertial pos="0 0 0.075" mass="0.15" diaginertia="0.00028665 0.00028665 1.08e-05"/>
      <geom name="housing0" type="capsule" fromto="0 0 0.01 0 0 0.15" size="0.011" mass="0" rgba="0.25 0.45 0.8 1"/>
      <body name="rod0">
        <joint name="slide0" type="slide" axis="0 0 1" range="-0.0452500999 0.0452499001"/>
        <inertial pos="0 0 0.2247851" mass="0.027" diaginertia="1.8333e-05 1.8333e-05 2.16e-07"/>
        <geom name="rod0" type="capsule" fromto="0 0 0.1797851 0 0 0.2697851" size="0.004" mass="0" rgba="0.8 0.8 0.85 1"/>
        <site name="tip0" pos="0 0 0.2697851" size="0.004"/>
      </body>
    </body>
    <body name="housing1" pos="0.129903811 0.027 0" quat="0.990891019 -0.0673331067 -0.116624364 0">
      <joint name="u1x" type="hinge" axis="1 0 0"/>
      <joint name="u1y" type="hinge" axis="0 1 0"/>
      <inertial pos="0 0 0.075" mass="0.15" diaginertia="0.00028665 0.00028665 1.08e-05"/>
      <geom name="housing1" type="capsule" fromto="0 0 0.01 0 0 0.15" size="0.011" mass="0" rgba="0.25 0.45 0.8 1"/>
      <body name="rod1">
        <joint name="slide1" type="slide" axis="0 0 1" range="-0.0452500999 0.0452499001"/>
        <inertial pos="0 0 0.2247851" mass="0.027" diaginertia="1.8333e-05 1.8333e-05 2.16e-07"/>
        <geom name="rod1" type="capsule" fromto="0 0 0.1797851 0 0 0.2697851" size="0.004" mass="0" rgba="0.8 0.8 0.85 1"/>
        <site name="tip1" pos="0 0 0.2697851" size="0.004"/>
      </body>
    </body>
    <body name="housing2" pos="-0.041569219 0.126 0" quat="0.990891019 0.0673331068 0.116624362 -0">
      <joint name="u2x" type="hinge" axis="1 0 0"/>
      <joint name="u2y" type="hinge" axis="0 1 0"/>
      <inertial pos="0 0 0.075" mass="0.15" diaginertia="0.00028665 0.00028665 1.08e-05"/>
      <geom name="housing2" type="capsule" fromto="0 0 0.01 0 0 0.15" size="0.011" mass="0" rgba="0.25 0.45 0.8 1"/>
      <body name="rod2">
        <joint name="slide2" type="slide" axis="0 0 1" range="-0.0452500996 0.0452499004"/>
        <inertial pos="0 0 0.2247851" mass="0.027" diaginertia="1.8333e-05 1.8333e-05 2.16e-07"/>
        <geom name="rod2" type="capsule" fromto="0 0 0.1797851 0 0 0.2697851" size="0.004" mass="0" rgba="0.8 0.8 0.85 1"/>
        <site name="tip2" pos="0 0 0.2697851" size="0.004"/>
      </body>
    </body>
    <body name="housing3" pos="-0.088334591 0.099 0" quat="0.990891019 0.134666214 0 -0">
      <joint name="u3x" type="hinge" axis="1 0 0"/>
      <joint name="u3y" type="hinge" axis="0 1 0"/>
      <inertial pos="0 0 0.075" mass="0.15" diaginertia="0.00028665 0.00028665 1.08e-05"/>
      <geom name="housing3" type="capsule" fromto="0 0 0.01 0 0 0.15" size="0.011" mass="0" rgba="0.25 0.45 0.8 1"/>
      <body name="rod3">
        <joint name="slide3" type="slide" axis="0 0 1" range="-0.0452500997 0.0452499003"/>
        <inertial pos="0 0 0.2247851" mass="0.027" diaginertia="1.8333e-05 1.8333e-05 2.16e-07"/>
        <geom name="rod3" type="capsule" fromto="0 0 0.1797851 0 0 0.2697851" size="0.004" mass="0" rgba="0.8 0.8 0.85 1"/>
        <site name="tip3" pos="0 0 0.2697851" size="0.004"/>
      </body>
    </body>
    <body name="housing4" pos="-0.088334591 -0.099 0" quat="0.990891019 -0.134666214 0 0">
      <joint name="u4x" type="hinge" axis="1 0 0"/>
      <joint name="u4y" type="hinge" axis="0 1 0"/>
      <inertial pos="0 0 0.075" mass="0.15" diaginertia="0.00028665 0.00028665 1.08e-05"/>
      <geom name="housing4" type="capsule" fromto="0 0 0.01 0 0 0.15" size="0.011" mass="0" rgba="0.25 0.45 0.8 1"/>
      <body name="rod4">
        <joint name="slide4" type="slide" axis="0 0 1" range="-0.0452500997 0.0452499003"/>
        <inertial pos="0 0 0.2247851" mass="0.027" diaginertia="1.8333e-05 1.8333e-05 2.16e-07"/>
        <geom name="rod4" type="capsule" fromto="0 0 0.1797851 0 0 0.2697851" size="0.004" mass="0" rgba="0.8 0.8 0.85 1"/>
        <site name="tip4" pos="0 0 0.2697851" size="0.004"/>
      </body>
    </body>
    <body name="housing5" pos="-0.041569219 -0.126 0" quat="0.990891019 -0.0673331068 0.116624362 0">
      <joint name="u5x" type="hinge" axis="1 0 0"/>
      <joint name="u5y" type="hinge" axis="0 1 0"/>
      <inertial pos="0 0 0.075" mass="0.15" diaginertia="0.00028665 0.00028665 1.08e-05"/>
      <geom name="housing5" type="capsule" fromto="0 0 0.01 0 0 0.15" size="0.011" mass="0" rgba="0.25 0.45 0.8 1"/>
      <body name="rod5">
        <joint name="slide5" type="slide" axis="0 0 1" range="-0.0452500996 0.0452499004"/>
        <inertial pos="0 0 0.2247851" mass="0.027" diaginertia="1.8333e-05 1.8333e-05 2.16e-07"/>
        <geom name="rod5" type="capsule" fromto="0 0 0.1797851 0 0 0.2697851" size="0.004" mass="0" rgba="0.8 0.8 0.85 1"/>
        <site name="tip5" pos="0 0 0.2697851" size="0.004"/>
      </body>
    </body>
  </worldbody>
  <equality>
    <connect name="joint0" site1="tip0" site2="pj0" solref="0.002 1" solimp="0.9999 0.9999 0.001 0.5 2"/>
    <connect name="joint1" site1="tip1" site2="pj1" solref="0.002 1" solimp="0.9999 0.9999 0.001 0.5 2"/>
    <connect name="joint2" site1="tip2" site2="pj2" solref="0.002 1" solimp="0.9999 0.9999 0.001 0.5 2"/>
    <connect name="joint3" site1="tip3" site2="pj3" solref="0.002 1" solimp="0.9999 0.9999 0.001 0.5 2"/>
    <connect name="joint4" site1="tip4" site2="pj4" solref="0.002 1" solimp="0.9999 0.9999 0.001 0.5 2"/>
    <connect name="joint5" site1="tip5" site2="pj5" solref="0.002 1" solimp="0.9999 0.9999 0.001 0.5 2"/>
  </equality>
  <actuator>
    <motor name="leg0" joint="slide0" gear="1" ctrlrange="-34 34"/>
    <motor name="leg1" joint="slide1" gear="1" ctrlrange="-34 34"/>
    <motor name="leg2" joint="slide2" gear="1" ctrlrange="-34 34"/>
    <motor name="leg3" joint="slide3" gear="1" ctrlrange="-34 34"/>
    <motor name="leg4" joint="slide4" gear="1" ctrlrange="-34 34"/>
    <motor name="leg5" joint="slide5" gear="1" ctrlrange="-34 34"/>
  </actuator>
  <sensor>
    <force name="ft_force" site="ft"/>
    <torque name="ft_torque" site="ft"/>
  </sensor>
</mujoco>
