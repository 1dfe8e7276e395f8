%YAML:1.0
---
name: "cam00"
image: "cam00.png"
width: 640
height: 480
cameraMatrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 554.2562584220408, 0., 319.5, 0., 554.2562584220408, 239.5, 0., 0., 1. ]
distCoeffs: !!opencv-matrix
   rows: 5
   cols: 1
   dt: d
   data: [ 0.01, -0.002, 0.0005, 0.0001, 0. ]
R: [ -3.041924001098632, 0.0, -0.0 ]
T: [ -0.0, 0.8955334711889903, 3.104516033455166 ]
