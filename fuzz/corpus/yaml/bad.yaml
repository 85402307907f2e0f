i: [1, 2
d: .inf
