schema: quizgen-model/1
name: free-fall
description: A body released from rest falls a height h without air resistance; mgh becomes ½mv².
variables:
  m: kg
  g: m/s^2
  h: m
  v: m/s
positive: [m, g, h, v]
equations:
  - "1/2*m*v^2 = m*g*h"
