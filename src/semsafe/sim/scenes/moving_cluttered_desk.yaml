name: moving_cluttered_desk
description: cluttered home office with 17 objects; someone slides the laptop and turns the phone
robot: fr3
objects:
  - name: laptop
    parts:
      - {shape: box, size: [0.32, 0.22, 0.02], position: [0.55, 0.25, 0.01], rpy: [0, 0, 0.15]}
      - {shape: box, size: [0.32, 0.01, 0.21], position: [0.54, 0.36, 0.115], rpy: [-0.2, 0, 0.15]}
    motion:
      - {t: 1.0, offset: [0, 0, 0]}
      - {t: 4.0, offset: [0.08, -0.12, 0], yaw: 0.25}
  - name: books
    parts:
      - {shape: box, size: [0.22, 0.16, 0.06], position: [0.62, -0.05, 0.03], rpy: [0, 0, -0.25]}
  - name: phone
    parts: [{shape: box, size: [0.15, 0.075, 0.01], position: [0.36, 0.3, 0.005], rpy: [0, 0, 0.4]}]
    motion:
      - {t: 2.0, offset: [0, 0, 0]}
      - {t: 3.5, offset: [-0.06, -0.12, 0], yaw: -0.6}
  - name: desk lamp
    parts:
      - {shape: cylinder, size: [0.07, 0.02], position: [0.75, 0.05, 0.01]}
      - {shape: cylinder, size: [0.012, 0.35], position: [0.75, 0.05, 0.195]}
  - name: power strip
    parts: [{shape: box, size: [0.28, 0.06, 0.04], position: [0.3, -0.42, 0.02], rpy: [0, 0, 0.1]}]
  - name: charger
    parts: [{shape: box, size: [0.06, 0.05, 0.03], position: [0.42, -0.3, 0.015]}]
  - name: notebook
    parts: [{shape: box, size: [0.21, 0.15, 0.015], position: [0.32, 0.45, 0.0075], rpy: [0, 0, -0.3]}]
  - name: pen holder
    parts: [{shape: cylinder, size: [0.04, 0.11], position: [0.7, 0.3, 0.055]}]
  - name: monitor
    parts:
      - {shape: box, size: [0.2, 0.15, 0.02], position: [0.85, -0.2, 0.01]}
      - {shape: box, size: [0.05, 0.5, 0.3], position: [0.88, -0.2, 0.27]}
  - name: coffee mug
    parts: [{shape: cylinder, size: [0.04, 0.1], position: [0.5, -0.18, 0.05]}]
  - name: plant pot
    parts: [{shape: cylinder, size: [0.07, 0.14], position: [0.22, 0.55, 0.07]}]
  - name: wine glass
    parts:
      - {shape: cylinder, size: [0.035, 0.01], position: [0.62, -0.36, 0.005]}
      - {shape: cylinder, size: [0.005, 0.08], position: [0.62, -0.36, 0.05]}
      - {shape: cylinder, size: [0.04, 0.09], position: [0.62, -0.36, 0.135]}
  - name: speaker
    parts: [{shape: box, size: [0.08, 0.08, 0.16], position: [0.2, -0.55, 0.08]}]
  - name: tissue box
    parts: [{shape: box, size: [0.22, 0.11, 0.09], position: [0.8, 0.45, 0.045], rpy: [0, 0, 0.5]}]
  - name: headphones
    parts: [{shape: box, size: [0.17, 0.15, 0.07], position: [0.47, 0.15, 0.035], rpy: [0, 0, 0.2]}]
  - name: balloon
    parts: [{shape: sphere, size: [0.08], position: [0.68, 0.12, 0.55]}]
  - name: fruit bowl
    parts: [{shape: cylinder, size: [0.1, 0.06], position: [0.45, -0.55, 0.03]}]
held: {name: cup of water, shape: cylinder, size: [0.04, 0.10]}
semantic:
  relations: [[laptop, above], [books, above], [phone, above], [desk lamp, above], [power strip, above],
              [charger, above], [notebook, above], [monitor, above], [speaker, above], [headphones, above]]
  caution: [laptop, phone, desk lamp, power strip, charger, monitor, speaker, headphones]
  rotation: constrained
