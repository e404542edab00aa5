tracking: {a: 1}
tracking: [1, 2]
