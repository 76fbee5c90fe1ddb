<?xml version="1.0" encoding="utf-8"?>
<!-- Action groups for the desktop arm (schema: labkit/hardware/actions.py; [DesktopArm] §2.2).
     steps are A4988 microsteps (1/16), dir 1 = positive joint direction. -->
<actions robot="desktop_arm" version="1">
  <group name="ACT_G0">
    <action>
      <motor axis="x" dir="1" steps="1024"/>
      <motor axis="y" dir="1" steps="2048"/>
    </action>
    <gripper state="close"/>
    <wait seconds="0.5"/>
    <action>
      <motor axis="x" dir="0" steps="1024"/>
      <motor axis="y" dir="0" steps="2048"/>
      <motor axis="z" dir="0" steps="512"/>
    </action>
    <gripper state="open"/>
  </group>
  <group name="wave">
    <action sync="false">
      <motor axis="x" dir="1" steps="512"/>
      <motor axis="x" dir="0" steps="512"/>
    </action>
  </group>
</actions>
