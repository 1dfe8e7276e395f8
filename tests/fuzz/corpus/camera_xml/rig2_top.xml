<?xml version="1.0"?>
<opencv_storage>
<!--
poseinit camera set (schema_version 1).
x_camera = R x_world + t; the camera looks along +z, image x right, y down;
pixel (0, 0) is the centre of the top-left pixel. K = [fx 0 cx; 0 fy cy; 0 0 1]
in pixels; distortion: OpenCV's k1 k2 p1 p2 [k3 [k4 k5 k6]]; image: the
silhouette, relative to this file's folder.
-->
<schema_version>1</schema_version>
<up>
  0. 1. 0.</up>
<cameras>
  <_>
    <name>cam00</name>
    <image>cam00.png</image>
    <width>640</width>
    <height>480</height>
    <K type_id="opencv-matrix">
      <rows>3</rows>
      <cols>3</cols>
      <dt>d</dt>
      <data>
        5.5425625842204079e+02 0. 3.1950000000000000e+02 0.
        5.5425625842204079e+02 2.3950000000000000e+02 0. 0. 1.</data></K>
    <distortion></distortion>
    <R type_id="opencv-matrix">
      <rows>3</rows>
      <cols>3</cols>
      <dt>d</dt>
      <data>
        1. 0. 0. 0. -9.9503719020998915e-01 9.9503719020998888e-02 0.
        -9.9503719020998888e-02 -9.9503719020998915e-01</data></R>
    <t type_id="opencv-matrix">
      <rows>3</rows>
      <cols>1</cols>
      <dt>d</dt>
      <data>
        0. 8.9553347118899029e-01 3.1045160334551660e+00</data></t></_>
  <_>
    <name>cam01</name>
    <image>cam01.png</image>
    <width>640</width>
    <height>480</height>
    <K type_id="opencv-matrix">
      <rows>3</rows>
      <cols>3</cols>
      <dt>d</dt>
      <data>
        5.5425625842204079e+02 0. 3.1950000000000000e+02 0.
        5.5425625842204079e+02 2.3950000000000000e+02 0. 0. 1.</data></K>
    <distortion></distortion>
    <R type_id="opencv-matrix">
      <rows>3</rows>
      <cols>3</cols>
      <dt>d</dt>
      <data>
        -1. 0. -1.2246467991473532e-16 1.2185691100232387e-17
        -9.9503719020998915e-01 -9.9503719020998888e-02
        -1.2185691100232392e-16 -9.9503719020998888e-02
        9.9503719020998915e-01</data></R>
    <t type_id="opencv-matrix">
      <rows>3</rows>
      <cols>1</cols>
      <dt>d</dt>
      <data>
        0. 8.9553347118899029e-01 3.1045160334551660e+00</data></t></_>
  <_>
    <name>cam02</name>
    <image>cam02.png</image>
    <width>640</width>
    <height>480</height>
    <K type_id="opencv-matrix">
      <rows>3</rows>
      <cols>3</cols>
      <dt>d</dt>
      <data>
        5.5425625842204079e+02 0. 3.1950000000000000e+02 0.
        5.5425625842204079e+02 2.3950000000000000e+02 0. 0. 1.</data></K>
    <distortion></distortion>
    <R type_id="opencv-matrix">
      <rows>3</rows>
      <cols>3</cols>
      <dt>d</dt>
      <data>
        1. 0. 0. 0. 0. 1. 0. -1. 0.</data></R>
    <t type_id="opencv-matrix">
      <rows>3</rows>
      <cols>1</cols>
      <dt>d</dt>
      <data>
        0. 0. 3.9149626863362670e+00</data></t></_></cameras>
</opencv_storage>
