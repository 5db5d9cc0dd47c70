%YAML:1.0
---
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 5.5425625842204079e+02, 0., 3.1950000000000000e+02, 0.,
       5.5425625842204079e+02, 2.3950000000000000e+02, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -1.2000000000000000e-01, 4.0000000000000001e-02,
       5.0000000000000001e-04, -2.9999999999999997e-04, 0. ]
eye_position_m: [ 5.3999999999999999e-02, 3.4000000000000002e-02,
    8.2000000000000003e-02 ]
eye_orientation_deg: [ 0., 0., 0. ]
