%YAML:1.0
---
cam00:
   image_width: 640
   image_height: 480
   camera_matrix: !!opencv-matrix
      rows: 3
      cols: 3
      dt: d
      data: [ 554.2562584220408, 0.0, 319.5, 0.0, 554.2562584220408, 239.5, 0.0, 0.0, 1.0 ]
   distortion_coefficients: !!opencv-matrix
      rows: 1
      cols: 5
      dt: d
      data: [ 0., 0., 0., 0., 0. ]
   rvec: !!opencv-matrix
      rows: 3
      cols: 1
      dt: d
      data: [ -3.041924001098632, 0.0, -0.0 ]
   tvec: !!opencv-matrix
      rows: 3
      cols: 1
      dt: d
      data: [ -0.0, 0.8955334711889903, 3.104516033455166 ]
cam01:
   image_width: 640
   image_height: 480
   camera_matrix: !!opencv-matrix
      rows: 3
      cols: 3
      dt: d
      data: [ 554.2562584220408, 0.0, 319.5, 0.0, 554.2562584220408, 239.5, 0.0, 0.0, 1.0 ]
   distortion_coefficients: !!opencv-matrix
      rows: 1
      cols: 5
      dt: d
      data: [ 0., 0., 0., 0., 0. ]
   rvec: !!opencv-matrix
      rows: 3
      cols: 1
      dt: d
      data: [ -1.5444468470697577, -0.13342029942053174, 2.6750604087143794 ]
   tvec: !!opencv-matrix
      rows: 3
      cols: 1
      dt: d
      data: [ 0.0, 0.8955334711889903, 3.104516033455166 ]
cam02:
   image_width: 640
   image_height: 480
   camera_matrix: !!opencv-matrix
      rows: 3
      cols: 3
      dt: d
      data: [ 554.2562584220408, 0.0, 319.5, 0.0, 554.2562584220408, 239.5, 0.0, 0.0, 1.0 ]
   distortion_coefficients: !!opencv-matrix
      rows: 1
      cols: 5
      dt: d
      data: [ 0., 0., 0., 0., 0. ]
   rvec: !!opencv-matrix
      rows: 3
      cols: 1
      dt: d
      data: [ -1.5444468470697559, 0.13342029942053174, -2.6750604087143786 ]
   tvec: !!opencv-matrix
      rows: 3
      cols: 1
      dt: d
      data: [ 0.0, 0.8955334711889903, 3.104516033455166 ]
