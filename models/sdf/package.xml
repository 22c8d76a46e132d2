<?xml version="1.0"?>
<package format="2">
  <name>gnosys_drake</name>
  <version>0.1.0</version>
  <description>SDFormat models of the GNOSYS playground: the KATANA 6M180 arm, the mobile base and the enclosure.</description>
  <maintainer email="gnosys-drake@example.org">gnosys_drake developers</maintainer>
  <license>BSD-3-Clause</license>
</package>
