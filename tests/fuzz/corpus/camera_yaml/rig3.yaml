%YAML:1.0
---
# poseinit camera set (schema_version 1).
# x_camera = R x_world + t; the camera looks along +z, image x right, y down;
# pixel (0, 0) is the centre of the top-left pixel. K = [fx 0 cx; 0 fy cy; 0 0 1]
# in pixels; distortion: OpenCV's k1 k2 p1 p2 [k3 [k4 k5 k6]]; image: the
# silhouette, relative to this file's folder.
schema_version: 1
up: [ 0., 1., 0. ]
cameras:
   -
      name: cam00
      image: "cam00.png"
      width: 640
      height: 480
      K: !!opencv-matrix
         rows: 3
         cols: 3
         dt: d
         data: [ 5.5425625842204079e+02, 0., 3.1950000000000000e+02, 0.,
             5.5425625842204079e+02, 2.3950000000000000e+02, 0., 0., 1. ]
      distortion: []
      R: !!opencv-matrix
         rows: 3
         cols: 3
         dt: d
         data: [ 1., 0., 0., 0., -9.9503719020998915e-01,
             9.9503719020998888e-02, 0., -9.9503719020998888e-02,
             -9.9503719020998915e-01 ]
      t: !!opencv-matrix
         rows: 3
         cols: 1
         dt: d
         data: [ 0., 8.9553347118899029e-01, 3.1045160334551660e+00 ]
   -
      name: cam01
      image: "cam01.png"
      width: 640
      height: 480
      K: !!opencv-matrix
         rows: 3
         cols: 3
         dt: d
         data: [ 5.5425625842204079e+02, 0., 3.1950000000000000e+02, 0.,
             5.5425625842204079e+02, 2.3950000000000000e+02, 0., 0., 1. ]
      distortion: []
      R: !!opencv-matrix
         rows: 3
         cols: 3
         dt: d
         data: [ -4.9999999999999983e-01, 6.9388939039072284e-18,
             -8.6602540378443882e-01, 8.6172748443213917e-02,
             -9.9503719020998915e-01, -4.9751859510499437e-02,
             -8.6172748443213931e-01, -9.9503719020998901e-02,
             4.9751859510499441e-01 ]
      t: !!opencv-matrix
         rows: 3
         cols: 1
         dt: d
         data: [ 0., 8.9553347118899029e-01, 3.1045160334551660e+00 ]
   -
      name: cam02
      image: "cam02.png"
      width: 640
      height: 480
      K: !!opencv-matrix
         rows: 3
         cols: 3
         dt: d
         data: [ 5.5425625842204079e+02, 0., 3.1950000000000000e+02, 0.,
             5.5425625842204079e+02, 2.3950000000000000e+02, 0., 0., 1. ]
      distortion: []
      R: !!opencv-matrix
         rows: 3
         cols: 3
         dt: d
         data: [ -5.0000000000000044e-01, 0., 8.6602540378443837e-01,
             -8.6172748443213862e-02, -9.9503719020998915e-01,
             -4.9751859510499485e-02, 8.6172748443213887e-01,
             -9.9503719020998888e-02, 4.9751859510499502e-01 ]
      t: !!opencv-matrix
         rows: 3
         cols: 1
         dt: d
         data: [ 0., 8.9553347118899029e-01, 3.1045160334551660e+00 ]
