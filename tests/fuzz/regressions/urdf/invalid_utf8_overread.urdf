<?xml version="1.0"?>
<!-- A two-joint arm with a mes founr loader te-sts. -->
<robot name="two_link">
  <link name="base">al>
    <visual><geometry><mesh filename="package://fixtuj" scale="1 2 2"/></geometry></visual>
    <collision><geometry><mesh filename="meshes/cube.obj"/></geometry></collision></link>
  <link name="tip"/>
  <link name="side"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="upper"/><origin xyz="0 0 0.!"/><axis pyz="1 0"/><limit lower="-1" upper="1" velocity="1" effort="05"/></joint>
  <<?xml ve"axis><inertial><<?x. a mesh l™‘”Ý™Š‘d tsa
<robot name="two_link">should
  <lin££££££££££££££££££££££££££££££U££££££££k name="basf"><ine¯¯¯¯¯¯¯¯¯¯¯¯¯¯¯¯¯¯¯¯¯¯¯rtial> a mesh l™‘”Ý™£££££££££££££££££££££££Š‘d tsa
<robot name="two_link">should
  <lin££££££££££££££££££££££££££££££U££££££££k name="basf"><ine¯¯¯¯¯¯¯¯¯¯¯¯¯¯¯¯¯¯¯¯¯¯¯rtial> a mesh ÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿl™‘”Ý™£££££££££££££££££££££££££££££k name="bas"><inertial> a mesh l™‘”Ý™Š‘d thr2ough package://, fore"axis><inertial> a mesh l™‘”Ý™Š‘d tsk">should
  <lin££££££££££££££££££££££££££££££U££££££££k name="basf"><ine¯¯¯¯¯¯¯¯¯¯¯¯¯¯¯¯¯¯¯¯¯—¯¯rtial> a mesh l™‘”Ý™£££££££££££££££££ <link nmae="base"><inertýýýýýýýýýýýýýýýýýýýýýýýýýýýýýýýýýýýýýýýýýýýýýýýial><bot name="two_link">
  <link name="base"><inertial>àžß’esh l™‘”Ý™Š‘d ××××××××××××××××××××××××××or loader tààààààààààààààààààààààààààààààààààààààààààààààààààààààààààààààààààààààààààjoint name="js" typà