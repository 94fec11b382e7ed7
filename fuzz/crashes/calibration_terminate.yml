%YAML:1.1
---
M1: !!opencv-matrix
   rows: 3
   : 1
   %YA]
cam1=[500 0 330; cols: 5
   dt: 0d 