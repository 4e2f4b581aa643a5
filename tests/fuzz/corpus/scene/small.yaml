objects:
  box: { name: "box", parts: [{ shape: box, size: [0.05, 0.05, 0.05] }], mass: 0.1, color: [1, 0, 0, 1] }
  nut: { name: "nut", parts: [{ shape: mesh, file: meshes/hex_nut.ply, scale: [1, 1, 1] }], mass: 0.05 }
containers:
  bowl: { name: "bowl", parts: [{ shape: cylinder, radius: 0.08, length: 0.01 }] }
