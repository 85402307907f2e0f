i: 3
u: 7
d: 2.5
s: hello
v: [1, 2.5, -3]
vi: [1, 2]
c: {d: 4, x: [a, b], y: {z: 1}}
