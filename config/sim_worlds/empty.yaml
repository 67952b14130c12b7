# Simulator world: open ground only (the paper's obstacle-free trajectory following).
bounds: {min: [-60, -60, 0], max: [60, 60, 20]}
ground: true
