<?xml version='1.0' encoding='utf-8'?>
<actions robot="desktop_arm" version="1" library="labkit-skills">
  <!-- action primitives ([DesktopArm] Table 4): per-motor direction and steps -->
  <group name="P01" primitive="1" title="take test tube" keywords="take the test tube|pick up the test tube|take test tube|grab the test tube">
    <action>
      <motor axis="x" dir="1" steps="1842" />
    </action>
    <gripper state="open" />
    <action>
      <motor axis="y" dir="1" steps="2560" />
      <motor axis="z" dir="0" steps="1707" />
    </action>
    <gripper state="close" />
    <wait seconds="0.3" />
    <action>
      <motor axis="y" dir="0" steps="2560" />
      <motor axis="z" dir="1" steps="1707" />
    </action>
    <action>
      <motor axis="x" dir="0" steps="1842" />
    </action>
  </group>
  <group name="P02" primitive="2" title="shake test tube" keywords="shake it side to side|shake it sideways|shake the test tube|shake|shake it">
    <action sync="false">
      <motor axis="x" dir="1" steps="461" />
      <motor axis="x" dir="0" steps="922" />
      <motor axis="x" dir="1" steps="922" />
      <motor axis="x" dir="0" steps="922" />
      <motor axis="x" dir="1" steps="461" />
    </action>
  </group>
  <group name="P03" primitive="3" title="stir" keywords="stir the solution|stir in a circle|stir|stirring|mix">
    <action>
      <motor axis="y" dir="1" steps="512" />
      <motor axis="z" dir="1" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="0" steps="512" />
      <motor axis="z" dir="1" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="0" steps="512" />
      <motor axis="z" dir="0" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="512" />
      <motor axis="z" dir="0" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="512" />
      <motor axis="z" dir="1" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="0" steps="512" />
      <motor axis="z" dir="1" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="0" steps="512" />
      <motor axis="z" dir="0" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="512" />
      <motor axis="z" dir="0" steps="512" />
    </action>
  </group>
  <group name="P04" primitive="4" title="liquid titration" keywords="titrate the liquid|add the liquid drop by drop|titrate|titration|liquid titration|add the liquid">
    <action>
      <motor axis="y" dir="0" steps="1707" />
    </action>
    <wait seconds="0.5" />
    <action>
      <motor axis="z" dir="1" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="0" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="1" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="0" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="1" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="0" steps="256" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="1707" />
    </action>
  </group>
  <group name="P05" primitive="5" title="rinse instrument" keywords="rinse the instrument|rinse the tube|rinse|wash">
    <action>
      <motor axis="x" dir="0" steps="921" />
    </action>
    <action>
      <motor axis="z" dir="1" steps="853" />
    </action>
    <action>
      <motor axis="z" dir="0" steps="853" />
    </action>
    <action>
      <motor axis="z" dir="1" steps="853" />
    </action>
    <action>
      <motor axis="z" dir="0" steps="853" />
    </action>
    <action>
      <motor axis="x" dir="1" steps="921" />
    </action>
  </group>
  <group name="P06" primitive="6" title="take glass rod" keywords="take the glass rod|get the glass rod|glass rod|get the rod">
    <action>
      <motor axis="x" dir="0" steps="1842" />
    </action>
    <gripper state="open" />
    <action>
      <motor axis="y" dir="1" steps="2560" />
      <motor axis="z" dir="0" steps="1707" />
    </action>
    <gripper state="close" />
    <wait seconds="0.3" />
    <action>
      <motor axis="y" dir="0" steps="2560" />
      <motor axis="z" dir="1" steps="1707" />
    </action>
    <action>
      <motor axis="x" dir="1" steps="1842" />
    </action>
  </group>
  <group name="P07" primitive="7" title="grip solid" keywords="grip the solid|clamp the solid|grip|pinch">
    <gripper state="open" />
    <action>
      <motor axis="y" dir="1" steps="3413" />
      <motor axis="z" dir="0" steps="1707" />
    </action>
    <gripper state="close" />
    <wait seconds="0.3" />
    <action>
      <motor axis="y" dir="0" steps="3413" />
      <motor axis="z" dir="1" steps="1707" />
    </action>
  </group>
  <group name="P08" primitive="8" title="place solid" keywords="place the solid|put the solid in the tube|put the solid in|drop the solid">
    <action>
      <motor axis="x" dir="1" steps="921" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="1707" />
      <motor axis="z" dir="1" steps="0" />
    </action>
    <gripper state="open" />
    <wait seconds="0.3" />
    <action>
      <motor axis="y" dir="0" steps="1707" />
      <motor axis="z" dir="1" steps="0" />
    </action>
    <action>
      <motor axis="x" dir="0" steps="921" />
    </action>
  </group>
  <group name="P09" primitive="9" title="place test tube" keywords="place the test tube|put the test tube back|return the test tube">
    <action>
      <motor axis="x" dir="1" steps="1842" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="2560" />
      <motor axis="z" dir="0" steps="1707" />
    </action>
    <gripper state="open" />
    <wait seconds="0.3" />
    <action>
      <motor axis="y" dir="0" steps="2560" />
      <motor axis="z" dir="1" steps="1707" />
    </action>
    <action>
      <motor axis="x" dir="0" steps="1842" />
    </action>
  </group>
  <group name="P10" primitive="10" title="take high test tube" keywords="raise the test tube|lift the tube up high|lift the test tube|hold it high|take high test tube">
    <action>
      <motor axis="y" dir="0" steps="3413" />
      <motor axis="z" dir="0" steps="3413" />
    </action>
    <wait seconds="1.0" />
    <action>
      <motor axis="y" dir="1" steps="3413" />
      <motor axis="z" dir="1" steps="3413" />
    </action>
  </group>
  <!-- action groups ([DesktopArm] Table 5): their primitives' items in order -->
  <group name="task1" primitives="1 4 2 9" title="Task 1">
    <action>
      <motor axis="x" dir="1" steps="1842" />
    </action>
    <gripper state="open" />
    <action>
      <motor axis="y" dir="1" steps="2560" />
      <motor axis="z" dir="0" steps="1707" />
    </action>
    <gripper state="close" />
    <wait seconds="0.3" />
    <action>
      <motor axis="y" dir="0" steps="2560" />
      <motor axis="z" dir="1" steps="1707" />
    </action>
    <action>
      <motor axis="x" dir="0" steps="1842" />
    </action>
    <action>
      <motor axis="y" dir="0" steps="1707" />
    </action>
    <wait seconds="0.5" />
    <action>
      <motor axis="z" dir="1" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="0" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="1" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="0" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="1" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="0" steps="256" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="1707" />
    </action>
    <action sync="false">
      <motor axis="x" dir="1" steps="461" />
      <motor axis="x" dir="0" steps="922" />
      <motor axis="x" dir="1" steps="922" />
      <motor axis="x" dir="0" steps="922" />
      <motor axis="x" dir="1" steps="461" />
    </action>
    <action>
      <motor axis="x" dir="1" steps="1842" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="2560" />
      <motor axis="z" dir="0" steps="1707" />
    </action>
    <gripper state="open" />
    <wait seconds="0.3" />
    <action>
      <motor axis="y" dir="0" steps="2560" />
      <motor axis="z" dir="1" steps="1707" />
    </action>
    <action>
      <motor axis="x" dir="0" steps="1842" />
    </action>
  </group>
  <group name="task2" primitives="1 7 8 4 9" title="Task 2">
    <action>
      <motor axis="x" dir="1" steps="1842" />
    </action>
    <gripper state="open" />
    <action>
      <motor axis="y" dir="1" steps="2560" />
      <motor axis="z" dir="0" steps="1707" />
    </action>
    <gripper state="close" />
    <wait seconds="0.3" />
    <action>
      <motor axis="y" dir="0" steps="2560" />
      <motor axis="z" dir="1" steps="1707" />
    </action>
    <action>
      <motor axis="x" dir="0" steps="1842" />
    </action>
    <gripper state="open" />
    <action>
      <motor axis="y" dir="1" steps="3413" />
      <motor axis="z" dir="0" steps="1707" />
    </action>
    <gripper state="close" />
    <wait seconds="0.3" />
    <action>
      <motor axis="y" dir="0" steps="3413" />
      <motor axis="z" dir="1" steps="1707" />
    </action>
    <action>
      <motor axis="x" dir="1" steps="921" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="1707" />
      <motor axis="z" dir="1" steps="0" />
    </action>
    <gripper state="open" />
    <wait seconds="0.3" />
    <action>
      <motor axis="y" dir="0" steps="1707" />
      <motor axis="z" dir="1" steps="0" />
    </action>
    <action>
      <motor axis="x" dir="0" steps="921" />
    </action>
    <action>
      <motor axis="y" dir="0" steps="1707" />
    </action>
    <wait seconds="0.5" />
    <action>
      <motor axis="z" dir="1" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="0" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="1" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="0" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="1" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="0" steps="256" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="1707" />
    </action>
    <action>
      <motor axis="x" dir="1" steps="1842" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="2560" />
      <motor axis="z" dir="0" steps="1707" />
    </action>
    <gripper state="open" />
    <wait seconds="0.3" />
    <action>
      <motor axis="y" dir="0" steps="2560" />
      <motor axis="z" dir="1" steps="1707" />
    </action>
    <action>
      <motor axis="x" dir="0" steps="1842" />
    </action>
  </group>
  <group name="task3" primitives="1 4 3 9 10" title="Task 3">
    <action>
      <motor axis="x" dir="1" steps="1842" />
    </action>
    <gripper state="open" />
    <action>
      <motor axis="y" dir="1" steps="2560" />
      <motor axis="z" dir="0" steps="1707" />
    </action>
    <gripper state="close" />
    <wait seconds="0.3" />
    <action>
      <motor axis="y" dir="0" steps="2560" />
      <motor axis="z" dir="1" steps="1707" />
    </action>
    <action>
      <motor axis="x" dir="0" steps="1842" />
    </action>
    <action>
      <motor axis="y" dir="0" steps="1707" />
    </action>
    <wait seconds="0.5" />
    <action>
      <motor axis="z" dir="1" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="0" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="1" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="0" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="1" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="0" steps="256" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="1707" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="512" />
      <motor axis="z" dir="1" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="0" steps="512" />
      <motor axis="z" dir="1" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="0" steps="512" />
      <motor axis="z" dir="0" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="512" />
      <motor axis="z" dir="0" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="512" />
      <motor axis="z" dir="1" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="0" steps="512" />
      <motor axis="z" dir="1" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="0" steps="512" />
      <motor axis="z" dir="0" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="512" />
      <motor axis="z" dir="0" steps="512" />
    </action>
    <action>
      <motor axis="x" dir="1" steps="1842" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="2560" />
      <motor axis="z" dir="0" steps="1707" />
    </action>
    <gripper state="open" />
    <wait seconds="0.3" />
    <action>
      <motor axis="y" dir="0" steps="2560" />
      <motor axis="z" dir="1" steps="1707" />
    </action>
    <action>
      <motor axis="x" dir="0" steps="1842" />
    </action>
    <action>
      <motor axis="y" dir="0" steps="3413" />
      <motor axis="z" dir="0" steps="3413" />
    </action>
    <wait seconds="1.0" />
    <action>
      <motor axis="y" dir="1" steps="3413" />
      <motor axis="z" dir="1" steps="3413" />
    </action>
  </group>
  <group name="task4" primitives="1 4 3 5 10 9" title="Task 4">
    <action>
      <motor axis="x" dir="1" steps="1842" />
    </action>
    <gripper state="open" />
    <action>
      <motor axis="y" dir="1" steps="2560" />
      <motor axis="z" dir="0" steps="1707" />
    </action>
    <gripper state="close" />
    <wait seconds="0.3" />
    <action>
      <motor axis="y" dir="0" steps="2560" />
      <motor axis="z" dir="1" steps="1707" />
    </action>
    <action>
      <motor axis="x" dir="0" steps="1842" />
    </action>
    <action>
      <motor axis="y" dir="0" steps="1707" />
    </action>
    <wait seconds="0.5" />
    <action>
      <motor axis="z" dir="1" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="0" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="1" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="0" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="1" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="0" steps="256" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="1707" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="512" />
      <motor axis="z" dir="1" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="0" steps="512" />
      <motor axis="z" dir="1" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="0" steps="512" />
      <motor axis="z" dir="0" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="512" />
      <motor axis="z" dir="0" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="512" />
      <motor axis="z" dir="1" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="0" steps="512" />
      <motor axis="z" dir="1" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="0" steps="512" />
      <motor axis="z" dir="0" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="512" />
      <motor axis="z" dir="0" steps="512" />
    </action>
    <action>
      <motor axis="x" dir="0" steps="921" />
    </action>
    <action>
      <motor axis="z" dir="1" steps="853" />
    </action>
    <action>
      <motor axis="z" dir="0" steps="853" />
    </action>
    <action>
      <motor axis="z" dir="1" steps="853" />
    </action>
    <action>
      <motor axis="z" dir="0" steps="853" />
    </action>
    <action>
      <motor axis="x" dir="1" steps="921" />
    </action>
    <action>
      <motor axis="y" dir="0" steps="3413" />
      <motor axis="z" dir="0" steps="3413" />
    </action>
    <wait seconds="1.0" />
    <action>
      <motor axis="y" dir="1" steps="3413" />
      <motor axis="z" dir="1" steps="3413" />
    </action>
    <action>
      <motor axis="x" dir="1" steps="1842" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="2560" />
      <motor axis="z" dir="0" steps="1707" />
    </action>
    <gripper state="open" />
    <wait seconds="0.3" />
    <action>
      <motor axis="y" dir="0" steps="2560" />
      <motor axis="z" dir="1" steps="1707" />
    </action>
    <action>
      <motor axis="x" dir="0" steps="1842" />
    </action>
  </group>
  <group name="task5" primitives="1 4 6 3 10 2 5 9" title="Task 5">
    <action>
      <motor axis="x" dir="1" steps="1842" />
    </action>
    <gripper state="open" />
    <action>
      <motor axis="y" dir="1" steps="2560" />
      <motor axis="z" dir="0" steps="1707" />
    </action>
    <gripper state="close" />
    <wait seconds="0.3" />
    <action>
      <motor axis="y" dir="0" steps="2560" />
      <motor axis="z" dir="1" steps="1707" />
    </action>
    <action>
      <motor axis="x" dir="0" steps="1842" />
    </action>
    <action>
      <motor axis="y" dir="0" steps="1707" />
    </action>
    <wait seconds="0.5" />
    <action>
      <motor axis="z" dir="1" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="0" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="1" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="0" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="1" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="0" steps="256" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="1707" />
    </action>
    <action>
      <motor axis="x" dir="0" steps="1842" />
    </action>
    <gripper state="open" />
    <action>
      <motor axis="y" dir="1" steps="2560" />
      <motor axis="z" dir="0" steps="1707" />
    </action>
    <gripper state="close" />
    <wait seconds="0.3" />
    <action>
      <motor axis="y" dir="0" steps="2560" />
      <motor axis="z" dir="1" steps="1707" />
    </action>
    <action>
      <motor axis="x" dir="1" steps="1842" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="512" />
      <motor axis="z" dir="1" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="0" steps="512" />
      <motor axis="z" dir="1" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="0" steps="512" />
      <motor axis="z" dir="0" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="512" />
      <motor axis="z" dir="0" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="512" />
      <motor axis="z" dir="1" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="0" steps="512" />
      <motor axis="z" dir="1" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="0" steps="512" />
      <motor axis="z" dir="0" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="512" />
      <motor axis="z" dir="0" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="0" steps="3413" />
      <motor axis="z" dir="0" steps="3413" />
    </action>
    <wait seconds="1.0" />
    <action>
      <motor axis="y" dir="1" steps="3413" />
      <motor axis="z" dir="1" steps="3413" />
    </action>
    <action sync="false">
      <motor axis="x" dir="1" steps="461" />
      <motor axis="x" dir="0" steps="922" />
      <motor axis="x" dir="1" steps="922" />
      <motor axis="x" dir="0" steps="922" />
      <motor axis="x" dir="1" steps="461" />
    </action>
    <action>
      <motor axis="x" dir="0" steps="921" />
    </action>
    <action>
      <motor axis="z" dir="1" steps="853" />
    </action>
    <action>
      <motor axis="z" dir="0" steps="853" />
    </action>
    <action>
      <motor axis="z" dir="1" steps="853" />
    </action>
    <action>
      <motor axis="z" dir="0" steps="853" />
    </action>
    <action>
      <motor axis="x" dir="1" steps="921" />
    </action>
    <action>
      <motor axis="x" dir="1" steps="1842" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="2560" />
      <motor axis="z" dir="0" steps="1707" />
    </action>
    <gripper state="open" />
    <wait seconds="0.3" />
    <action>
      <motor axis="y" dir="0" steps="2560" />
      <motor axis="z" dir="1" steps="1707" />
    </action>
    <action>
      <motor axis="x" dir="0" steps="1842" />
    </action>
  </group>
  <group name="task6" primitives="1 10 7 8 4 6 3 9" title="Task 6">
    <action>
      <motor axis="x" dir="1" steps="1842" />
    </action>
    <gripper state="open" />
    <action>
      <motor axis="y" dir="1" steps="2560" />
      <motor axis="z" dir="0" steps="1707" />
    </action>
    <gripper state="close" />
    <wait seconds="0.3" />
    <action>
      <motor axis="y" dir="0" steps="2560" />
      <motor axis="z" dir="1" steps="1707" />
    </action>
    <action>
      <motor axis="x" dir="0" steps="1842" />
    </action>
    <action>
      <motor axis="y" dir="0" steps="3413" />
      <motor axis="z" dir="0" steps="3413" />
    </action>
    <wait seconds="1.0" />
    <action>
      <motor axis="y" dir="1" steps="3413" />
      <motor axis="z" dir="1" steps="3413" />
    </action>
    <gripper state="open" />
    <action>
      <motor axis="y" dir="1" steps="3413" />
      <motor axis="z" dir="0" steps="1707" />
    </action>
    <gripper state="close" />
    <wait seconds="0.3" />
    <action>
      <motor axis="y" dir="0" steps="3413" />
      <motor axis="z" dir="1" steps="1707" />
    </action>
    <action>
      <motor axis="x" dir="1" steps="921" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="1707" />
      <motor axis="z" dir="1" steps="0" />
    </action>
    <gripper state="open" />
    <wait seconds="0.3" />
    <action>
      <motor axis="y" dir="0" steps="1707" />
      <motor axis="z" dir="1" steps="0" />
    </action>
    <action>
      <motor axis="x" dir="0" steps="921" />
    </action>
    <action>
      <motor axis="y" dir="0" steps="1707" />
    </action>
    <wait seconds="0.5" />
    <action>
      <motor axis="z" dir="1" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="0" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="1" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="0" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="1" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="0" steps="256" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="1707" />
    </action>
    <action>
      <motor axis="x" dir="0" steps="1842" />
    </action>
    <gripper state="open" />
    <action>
      <motor axis="y" dir="1" steps="2560" />
      <motor axis="z" dir="0" steps="1707" />
    </action>
    <gripper state="close" />
    <wait seconds="0.3" />
    <action>
      <motor axis="y" dir="0" steps="2560" />
      <motor axis="z" dir="1" steps="1707" />
    </action>
    <action>
      <motor axis="x" dir="1" steps="1842" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="512" />
      <motor axis="z" dir="1" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="0" steps="512" />
      <motor axis="z" dir="1" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="0" steps="512" />
      <motor axis="z" dir="0" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="512" />
      <motor axis="z" dir="0" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="512" />
      <motor axis="z" dir="1" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="0" steps="512" />
      <motor axis="z" dir="1" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="0" steps="512" />
      <motor axis="z" dir="0" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="512" />
      <motor axis="z" dir="0" steps="512" />
    </action>
    <action>
      <motor axis="x" dir="1" steps="1842" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="2560" />
      <motor axis="z" dir="0" steps="1707" />
    </action>
    <gripper state="open" />
    <wait seconds="0.3" />
    <action>
      <motor axis="y" dir="0" steps="2560" />
      <motor axis="z" dir="1" steps="1707" />
    </action>
    <action>
      <motor axis="x" dir="0" steps="1842" />
    </action>
  </group>
  <group name="task7" primitives="1 4 2 3 5 7 8 9" title="Task 7">
    <action>
      <motor axis="x" dir="1" steps="1842" />
    </action>
    <gripper state="open" />
    <action>
      <motor axis="y" dir="1" steps="2560" />
      <motor axis="z" dir="0" steps="1707" />
    </action>
    <gripper state="close" />
    <wait seconds="0.3" />
    <action>
      <motor axis="y" dir="0" steps="2560" />
      <motor axis="z" dir="1" steps="1707" />
    </action>
    <action>
      <motor axis="x" dir="0" steps="1842" />
    </action>
    <action>
      <motor axis="y" dir="0" steps="1707" />
    </action>
    <wait seconds="0.5" />
    <action>
      <motor axis="z" dir="1" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="0" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="1" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="0" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="1" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="0" steps="256" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="1707" />
    </action>
    <action sync="false">
      <motor axis="x" dir="1" steps="461" />
      <motor axis="x" dir="0" steps="922" />
      <motor axis="x" dir="1" steps="922" />
      <motor axis="x" dir="0" steps="922" />
      <motor axis="x" dir="1" steps="461" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="512" />
      <motor axis="z" dir="1" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="0" steps="512" />
      <motor axis="z" dir="1" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="0" steps="512" />
      <motor axis="z" dir="0" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="512" />
      <motor axis="z" dir="0" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="512" />
      <motor axis="z" dir="1" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="0" steps="512" />
      <motor axis="z" dir="1" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="0" steps="512" />
      <motor axis="z" dir="0" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="512" />
      <motor axis="z" dir="0" steps="512" />
    </action>
    <action>
      <motor axis="x" dir="0" steps="921" />
    </action>
    <action>
      <motor axis="z" dir="1" steps="853" />
    </action>
    <action>
      <motor axis="z" dir="0" steps="853" />
    </action>
    <action>
      <motor axis="z" dir="1" steps="853" />
    </action>
    <action>
      <motor axis="z" dir="0" steps="853" />
    </action>
    <action>
      <motor axis="x" dir="1" steps="921" />
    </action>
    <gripper state="open" />
    <action>
      <motor axis="y" dir="1" steps="3413" />
      <motor axis="z" dir="0" steps="1707" />
    </action>
    <gripper state="close" />
    <wait seconds="0.3" />
    <action>
      <motor axis="y" dir="0" steps="3413" />
      <motor axis="z" dir="1" steps="1707" />
    </action>
    <action>
      <motor axis="x" dir="1" steps="921" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="1707" />
      <motor axis="z" dir="1" steps="0" />
    </action>
    <gripper state="open" />
    <wait seconds="0.3" />
    <action>
      <motor axis="y" dir="0" steps="1707" />
      <motor axis="z" dir="1" steps="0" />
    </action>
    <action>
      <motor axis="x" dir="0" steps="921" />
    </action>
    <action>
      <motor axis="x" dir="1" steps="1842" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="2560" />
      <motor axis="z" dir="0" steps="1707" />
    </action>
    <gripper state="open" />
    <wait seconds="0.3" />
    <action>
      <motor axis="y" dir="0" steps="2560" />
      <motor axis="z" dir="1" steps="1707" />
    </action>
    <action>
      <motor axis="x" dir="0" steps="1842" />
    </action>
  </group>
  <group name="task8" primitives="1 7 8 9 1 4 2 9" title="Task 8">
    <action>
      <motor axis="x" dir="1" steps="1842" />
    </action>
    <gripper state="open" />
    <action>
      <motor axis="y" dir="1" steps="2560" />
      <motor axis="z" dir="0" steps="1707" />
    </action>
    <gripper state="close" />
    <wait seconds="0.3" />
    <action>
      <motor axis="y" dir="0" steps="2560" />
      <motor axis="z" dir="1" steps="1707" />
    </action>
    <action>
      <motor axis="x" dir="0" steps="1842" />
    </action>
    <gripper state="open" />
    <action>
      <motor axis="y" dir="1" steps="3413" />
      <motor axis="z" dir="0" steps="1707" />
    </action>
    <gripper state="close" />
    <wait seconds="0.3" />
    <action>
      <motor axis="y" dir="0" steps="3413" />
      <motor axis="z" dir="1" steps="1707" />
    </action>
    <action>
      <motor axis="x" dir="1" steps="921" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="1707" />
      <motor axis="z" dir="1" steps="0" />
    </action>
    <gripper state="open" />
    <wait seconds="0.3" />
    <action>
      <motor axis="y" dir="0" steps="1707" />
      <motor axis="z" dir="1" steps="0" />
    </action>
    <action>
      <motor axis="x" dir="0" steps="921" />
    </action>
    <action>
      <motor axis="x" dir="1" steps="1842" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="2560" />
      <motor axis="z" dir="0" steps="1707" />
    </action>
    <gripper state="open" />
    <wait seconds="0.3" />
    <action>
      <motor axis="y" dir="0" steps="2560" />
      <motor axis="z" dir="1" steps="1707" />
    </action>
    <action>
      <motor axis="x" dir="0" steps="1842" />
    </action>
    <action>
      <motor axis="x" dir="1" steps="1842" />
    </action>
    <gripper state="open" />
    <action>
      <motor axis="y" dir="1" steps="2560" />
      <motor axis="z" dir="0" steps="1707" />
    </action>
    <gripper state="close" />
    <wait seconds="0.3" />
    <action>
      <motor axis="y" dir="0" steps="2560" />
      <motor axis="z" dir="1" steps="1707" />
    </action>
    <action>
      <motor axis="x" dir="0" steps="1842" />
    </action>
    <action>
      <motor axis="y" dir="0" steps="1707" />
    </action>
    <wait seconds="0.5" />
    <action>
      <motor axis="z" dir="1" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="0" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="1" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="0" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="1" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="0" steps="256" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="1707" />
    </action>
    <action sync="false">
      <motor axis="x" dir="1" steps="461" />
      <motor axis="x" dir="0" steps="922" />
      <motor axis="x" dir="1" steps="922" />
      <motor axis="x" dir="0" steps="922" />
      <motor axis="x" dir="1" steps="461" />
    </action>
    <action>
      <motor axis="x" dir="1" steps="1842" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="2560" />
      <motor axis="z" dir="0" steps="1707" />
    </action>
    <gripper state="open" />
    <wait seconds="0.3" />
    <action>
      <motor axis="y" dir="0" steps="2560" />
      <motor axis="z" dir="1" steps="1707" />
    </action>
    <action>
      <motor axis="x" dir="0" steps="1842" />
    </action>
  </group>
  <group name="task9" primitives="1 5 10 4 2" title="Task 9">
    <action>
      <motor axis="x" dir="1" steps="1842" />
    </action>
    <gripper state="open" />
    <action>
      <motor axis="y" dir="1" steps="2560" />
      <motor axis="z" dir="0" steps="1707" />
    </action>
    <gripper state="close" />
    <wait seconds="0.3" />
    <action>
      <motor axis="y" dir="0" steps="2560" />
      <motor axis="z" dir="1" steps="1707" />
    </action>
    <action>
      <motor axis="x" dir="0" steps="1842" />
    </action>
    <action>
      <motor axis="x" dir="0" steps="921" />
    </action>
    <action>
      <motor axis="z" dir="1" steps="853" />
    </action>
    <action>
      <motor axis="z" dir="0" steps="853" />
    </action>
    <action>
      <motor axis="z" dir="1" steps="853" />
    </action>
    <action>
      <motor axis="z" dir="0" steps="853" />
    </action>
    <action>
      <motor axis="x" dir="1" steps="921" />
    </action>
    <action>
      <motor axis="y" dir="0" steps="3413" />
      <motor axis="z" dir="0" steps="3413" />
    </action>
    <wait seconds="1.0" />
    <action>
      <motor axis="y" dir="1" steps="3413" />
      <motor axis="z" dir="1" steps="3413" />
    </action>
    <action>
      <motor axis="y" dir="0" steps="1707" />
    </action>
    <wait seconds="0.5" />
    <action>
      <motor axis="z" dir="1" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="0" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="1" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="0" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="1" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="0" steps="256" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="1707" />
    </action>
    <action sync="false">
      <motor axis="x" dir="1" steps="461" />
      <motor axis="x" dir="0" steps="922" />
      <motor axis="x" dir="1" steps="922" />
      <motor axis="x" dir="0" steps="922" />
      <motor axis="x" dir="1" steps="461" />
    </action>
  </group>
  <group name="task10" primitives="1 2 4 3 5 7 8 9" title="Task 10">
    <action>
      <motor axis="x" dir="1" steps="1842" />
    </action>
    <gripper state="open" />
    <action>
      <motor axis="y" dir="1" steps="2560" />
      <motor axis="z" dir="0" steps="1707" />
    </action>
    <gripper state="close" />
    <wait seconds="0.3" />
    <action>
      <motor axis="y" dir="0" steps="2560" />
      <motor axis="z" dir="1" steps="1707" />
    </action>
    <action>
      <motor axis="x" dir="0" steps="1842" />
    </action>
    <action sync="false">
      <motor axis="x" dir="1" steps="461" />
      <motor axis="x" dir="0" steps="922" />
      <motor axis="x" dir="1" steps="922" />
      <motor axis="x" dir="0" steps="922" />
      <motor axis="x" dir="1" steps="461" />
    </action>
    <action>
      <motor axis="y" dir="0" steps="1707" />
    </action>
    <wait seconds="0.5" />
    <action>
      <motor axis="z" dir="1" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="0" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="1" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="0" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="1" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="0" steps="256" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="1707" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="512" />
      <motor axis="z" dir="1" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="0" steps="512" />
      <motor axis="z" dir="1" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="0" steps="512" />
      <motor axis="z" dir="0" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="512" />
      <motor axis="z" dir="0" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="512" />
      <motor axis="z" dir="1" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="0" steps="512" />
      <motor axis="z" dir="1" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="0" steps="512" />
      <motor axis="z" dir="0" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="512" />
      <motor axis="z" dir="0" steps="512" />
    </action>
    <action>
      <motor axis="x" dir="0" steps="921" />
    </action>
    <action>
      <motor axis="z" dir="1" steps="853" />
    </action>
    <action>
      <motor axis="z" dir="0" steps="853" />
    </action>
    <action>
      <motor axis="z" dir="1" steps="853" />
    </action>
    <action>
      <motor axis="z" dir="0" steps="853" />
    </action>
    <action>
      <motor axis="x" dir="1" steps="921" />
    </action>
    <gripper state="open" />
    <action>
      <motor axis="y" dir="1" steps="3413" />
      <motor axis="z" dir="0" steps="1707" />
    </action>
    <gripper state="close" />
    <wait seconds="0.3" />
    <action>
      <motor axis="y" dir="0" steps="3413" />
      <motor axis="z" dir="1" steps="1707" />
    </action>
    <action>
      <motor axis="x" dir="1" steps="921" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="1707" />
      <motor axis="z" dir="1" steps="0" />
    </action>
    <gripper state="open" />
    <wait seconds="0.3" />
    <action>
      <motor axis="y" dir="0" steps="1707" />
      <motor axis="z" dir="1" steps="0" />
    </action>
    <action>
      <motor axis="x" dir="0" steps="921" />
    </action>
    <action>
      <motor axis="x" dir="1" steps="1842" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="2560" />
      <motor axis="z" dir="0" steps="1707" />
    </action>
    <gripper state="open" />
    <wait seconds="0.3" />
    <action>
      <motor axis="y" dir="0" steps="2560" />
      <motor axis="z" dir="1" steps="1707" />
    </action>
    <action>
      <motor axis="x" dir="0" steps="1842" />
    </action>
  </group>
  <group name="task11" primitives="1 7 8 4 3 10 2 5 9" title="Task 11">
    <action>
      <motor axis="x" dir="1" steps="1842" />
    </action>
    <gripper state="open" />
    <action>
      <motor axis="y" dir="1" steps="2560" />
      <motor axis="z" dir="0" steps="1707" />
    </action>
    <gripper state="close" />
    <wait seconds="0.3" />
    <action>
      <motor axis="y" dir="0" steps="2560" />
      <motor axis="z" dir="1" steps="1707" />
    </action>
    <action>
      <motor axis="x" dir="0" steps="1842" />
    </action>
    <gripper state="open" />
    <action>
      <motor axis="y" dir="1" steps="3413" />
      <motor axis="z" dir="0" steps="1707" />
    </action>
    <gripper state="close" />
    <wait seconds="0.3" />
    <action>
      <motor axis="y" dir="0" steps="3413" />
      <motor axis="z" dir="1" steps="1707" />
    </action>
    <action>
      <motor axis="x" dir="1" steps="921" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="1707" />
      <motor axis="z" dir="1" steps="0" />
    </action>
    <gripper state="open" />
    <wait seconds="0.3" />
    <action>
      <motor axis="y" dir="0" steps="1707" />
      <motor axis="z" dir="1" steps="0" />
    </action>
    <action>
      <motor axis="x" dir="0" steps="921" />
    </action>
    <action>
      <motor axis="y" dir="0" steps="1707" />
    </action>
    <wait seconds="0.5" />
    <action>
      <motor axis="z" dir="1" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="0" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="1" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="0" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="1" steps="256" />
    </action>
    <action>
      <motor axis="z" dir="0" steps="256" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="1707" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="512" />
      <motor axis="z" dir="1" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="0" steps="512" />
      <motor axis="z" dir="1" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="0" steps="512" />
      <motor axis="z" dir="0" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="512" />
      <motor axis="z" dir="0" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="512" />
      <motor axis="z" dir="1" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="0" steps="512" />
      <motor axis="z" dir="1" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="0" steps="512" />
      <motor axis="z" dir="0" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="512" />
      <motor axis="z" dir="0" steps="512" />
    </action>
    <action>
      <motor axis="y" dir="0" steps="3413" />
      <motor axis="z" dir="0" steps="3413" />
    </action>
    <wait seconds="1.0" />
    <action>
      <motor axis="y" dir="1" steps="3413" />
      <motor axis="z" dir="1" steps="3413" />
    </action>
    <action sync="false">
      <motor axis="x" dir="1" steps="461" />
      <motor axis="x" dir="0" steps="922" />
      <motor axis="x" dir="1" steps="922" />
      <motor axis="x" dir="0" steps="922" />
      <motor axis="x" dir="1" steps="461" />
    </action>
    <action>
      <motor axis="x" dir="0" steps="921" />
    </action>
    <action>
      <motor axis="z" dir="1" steps="853" />
    </action>
    <action>
      <motor axis="z" dir="0" steps="853" />
    </action>
    <action>
      <motor axis="z" dir="1" steps="853" />
    </action>
    <action>
      <motor axis="z" dir="0" steps="853" />
    </action>
    <action>
      <motor axis="x" dir="1" steps="921" />
    </action>
    <action>
      <motor axis="x" dir="1" steps="1842" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="2560" />
      <motor axis="z" dir="0" steps="1707" />
    </action>
    <gripper state="open" />
    <wait seconds="0.3" />
    <action>
      <motor axis="y" dir="0" steps="2560" />
      <motor axis="z" dir="1" steps="1707" />
    </action>
    <action>
      <motor axis="x" dir="0" steps="1842" />
    </action>
  </group>
  <group name="task12" primitives="1 5 9" title="Task 12">
    <action>
      <motor axis="x" dir="1" steps="1842" />
    </action>
    <gripper state="open" />
    <action>
      <motor axis="y" dir="1" steps="2560" />
      <motor axis="z" dir="0" steps="1707" />
    </action>
    <gripper state="close" />
    <wait seconds="0.3" />
    <action>
      <motor axis="y" dir="0" steps="2560" />
      <motor axis="z" dir="1" steps="1707" />
    </action>
    <action>
      <motor axis="x" dir="0" steps="1842" />
    </action>
    <action>
      <motor axis="x" dir="0" steps="921" />
    </action>
    <action>
      <motor axis="z" dir="1" steps="853" />
    </action>
    <action>
      <motor axis="z" dir="0" steps="853" />
    </action>
    <action>
      <motor axis="z" dir="1" steps="853" />
    </action>
    <action>
      <motor axis="z" dir="0" steps="853" />
    </action>
    <action>
      <motor axis="x" dir="1" steps="921" />
    </action>
    <action>
      <motor axis="x" dir="1" steps="1842" />
    </action>
    <action>
      <motor axis="y" dir="1" steps="2560" />
      <motor axis="z" dir="0" steps="1707" />
    </action>
    <gripper state="open" />
    <wait seconds="0.3" />
    <action>
      <motor axis="y" dir="0" steps="2560" />
      <motor axis="z" dir="1" steps="1707" />
    </action>
    <action>
      <motor axis="x" dir="0" steps="1842" />
    </action>
  </group>
</actions>