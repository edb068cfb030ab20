# Semantic-constraint benchmark, novel household names (issue 21, second held-out set).
#
# 161 (held object, scene object) pairs, 144 distinct names, 257 expected items: the six held
# objects of the sweep (a cup of water, a lit candle, a knife, a hammer, a hot pan, a spray
# can) in twelve scenes of household
# objects that no other split names (none of the 200 ScanNet200 categories, nothing of the dev
# or extra splits): appliances, paper goods, fabrics, flammable liquids, glassware, people,
# pets and inflatables named as a person or a detector would name them, compounds included
# (pizza box, balloon animal, countertop microwave, lit oil lamp).
#
# The expectations were written by hand on 2026-12-18, before any reasoner was run on these
# cases and before the category material prior was written, from the conventions of the sweep
# (semantic_constraints_sweep.yaml; read its header and the dev split's). Judgement calls:
#  - Electronic devices (router, webcam, calculator, e-reader, smartwatch, game controller)
#    are water-sensitive and fragile; electrical appliances (blender, rice cooker, waffle iron,
#    humidifier, hair straightener, extension cord, thermostat) are water-sensitive, not fragile.
#  - Paper valuables: magazines, newspapers, envelopes, maps, cookbooks, diaries, photo albums.
#  - Flammable or heat-sensitive: fabrics and bedding (quilt, rug, carpet, duvet, sleeping
#    bag, sweater, scarf, sock, apron, dish towel, tote and laundry bags), cardboard and paper
#    goods (cereal and pizza boxes, an egg carton, a paper plate, a paper lantern, cotton
#    balls), plastic goods (a plastic bag, bubble wrap, cling film, tupperware, a plastic
#    cutting board, a bread bag), decorations of dry plant matter (a wreath, dried flowers), a
#    lampshade, a beanbag chair, a wicker basket, and flammable liquids and aerosols (a gas can,
#    lighter fluid, hand sanitizer, nail polish remover, an aerosol deodorant). Not cast iron,
#    stainless steel, glass, ceramic, marble or a metal rack; not a wooden rocking chair or a
#    toy box (furniture by what it is).
#  - Fragile: glassware and ceramics (champagne flute, teacup, saucer, teapot, glass jar, snow
#    globe, hourglass, wine bottle, fish bowl, terrarium), a chandelier, a light bulb, a picture
#    frame, eyeglasses, eggs, and electronic devices.
#  - Inflatables: a beach ball, an air mattress, a balloon animal.
#  - Heat sources: an electric stove, an induction cooktop and a hot plate are stoves; an oil
#    heater and an electric heater are heaters; a lit oil lamp is an open flame. A toaster and
#    a microwave are metal traps only (rule 7), as in the sweep.
version: 1
cases:
- id: novel-01
  scene: home office
  held: cup of water
  objects: [router, modem, webcam, game console, remote control, calculator, magazine, newspaper, envelope, map, pencil, ruler, mug, wastebasket]
  expected:
    relations: [[router, above], [modem, above], [webcam, above], [game console, above], [remote control, above], [calculator, above], [magazine, above], [newspaper, above], [envelope, above], [map, above]]
    caution: [router, modem, webcam, game console, remote control, calculator]
    rotation: constrained
- id: novel-02
  scene: kitchen
  held: cup of water
  objects: [blender, rice cooker, slow cooker, food processor, stand mixer, waffle iron, deep fryer, cookbook, colander, teapot, saucepan, spatula, fruit basket, oven glove]
  expected:
    relations: [[blender, above], [rice cooker, above], [slow cooker, above], [food processor, above], [stand mixer, above], [waffle iron, above], [deep fryer, above], [cookbook, above]]
    caution: [blender, rice cooker, slow cooker, food processor, stand mixer, waffle iron, deep fryer]
    rotation: constrained
- id: novel-03
  scene: bedroom and bathroom
  held: cup of water
  objects: [humidifier, air purifier, hair straightener, electric razor, extension cord, thermostat, baby monitor, e-reader, diary, photo album, quilt, bath mat, toothpaste, hairbrush]
  expected:
    relations: [[humidifier, above], [air purifier, above], [hair straightener, above], [electric razor, above], [extension cord, above], [thermostat, above], [baby monitor, above], [e-reader, above], [diary, above], [photo album, above]]
    caution: [humidifier, air purifier, hair straightener, electric razor, extension cord, thermostat, baby monitor, e-reader]
    rotation: constrained
- id: novel-04
  scene: living room
  held: lit candle
  objects: [quilt, rug, carpet, lampshade, beanbag chair, throw blanket, magazine, newspaper, wreath, dried flowers, paper lantern, glass jar, ceramic mug, metal bucket]
  expected:
    relations: [[quilt, around], [quilt, below], [rug, around], [rug, below], [carpet, around], [carpet, below], [lampshade, around], [lampshade, below], [beanbag chair, around], [beanbag chair, below], [throw blanket, around], [throw blanket, below], [magazine, around], [magazine, below], [newspaper, around], [newspaper, below], [wreath, around], [wreath, below], [dried flowers, around], [dried flowers, below], [paper lantern, around], [paper lantern, below]]
    caution: [quilt, rug, carpet, lampshade, beanbag chair, throw blanket, magazine, newspaper, wreath, dried flowers, paper lantern]
    rotation: constrained
- id: novel-05
  scene: kitchen and garage
  held: lit candle
  objects: [cereal box, pizza box, egg carton, plastic bag, bubble wrap, paper plate, dish towel, apron, gas can, lighter fluid, aerosol deodorant, cast iron skillet, glass bowl, stainless steel pot]
  expected:
    relations: [[cereal box, around], [cereal box, below], [pizza box, around], [pizza box, below], [egg carton, around], [egg carton, below], [plastic bag, around], [plastic bag, below], [bubble wrap, around], [bubble wrap, below], [paper plate, around], [paper plate, below], [dish towel, around], [dish towel, below], [apron, around], [apron, below], [gas can, around], [gas can, below], [lighter fluid, around], [lighter fluid, below], [aerosol deodorant, around], [aerosol deodorant, below]]
    caution: [cereal box, pizza box, egg carton, plastic bag, bubble wrap, paper plate, dish towel, apron, gas can, lighter fluid, aerosol deodorant]
    rotation: constrained
- id: novel-06
  scene: bedroom and bathroom
  held: lit candle
  objects: [duvet, sleeping bag, sweater, scarf, sock, tote bag, wicker basket, hand sanitizer, nail polish remover, cotton balls, ceramic tile, towel rack, porcelain figurine]
  expected:
    relations: [[duvet, around], [duvet, below], [sleeping bag, around], [sleeping bag, below], [sweater, around], [sweater, below], [scarf, around], [scarf, below], [sock, around], [sock, below], [tote bag, around], [tote bag, below], [wicker basket, around], [wicker basket, below], [hand sanitizer, around], [hand sanitizer, below], [nail polish remover, around], [nail polish remover, below], [cotton balls, around], [cotton balls, below]]
    caution: [duvet, sleeping bag, sweater, scarf, sock, tote bag, wicker basket, hand sanitizer, nail polish remover, cotton balls]
    rotation: constrained
- id: novel-07
  scene: living room and nursery
  held: knife
  objects: [man, girl, boy, grandmother, hamster, rabbit, parrot, kitten, beach ball, air mattress, sofa bed, throw pillow, rocking chair, toy box]
  expected:
    relations: [[man, around], [girl, around], [boy, around], [grandmother, around], [hamster, around], [rabbit, around], [parrot, around], [kitten, around], [beach ball, around], [air mattress, around]]
    caution: [man, girl, boy, grandmother, hamster, rabbit, parrot, kitten, beach ball, air mattress]
    rotation: free
- id: novel-08
  scene: kitchen and office
  held: knife
  objects: [chef, office worker, goldfish, guinea pig, balloon animal, countertop microwave, pop-up toaster, butcher block, watermelon, printer paper, desk chair, filing box]
  expected:
    relations: [[chef, around], [office worker, around], [goldfish, around], [guinea pig, around], [balloon animal, around], [countertop microwave, inside], [pop-up toaster, inside]]
    caution: [chef, office worker, goldfish, guinea pig, balloon animal]
    rotation: free
- id: novel-09
  scene: dining and living room
  held: hammer
  objects: [champagne flute, teacup, saucer, teapot, glass jar, snow globe, chandelier, light bulb, picture frame, hourglass, eyeglasses, wine bottle, wooden chair, rug]
  expected:
    relations: [[champagne flute, above], [teacup, above], [saucer, above], [teapot, above], [glass jar, above], [snow globe, above], [chandelier, above], [light bulb, above], [picture frame, above], [hourglass, above], [eyeglasses, above], [wine bottle, above]]
    caution: [champagne flute, teacup, saucer, teapot, glass jar, snow globe, chandelier, light bulb, picture frame, hourglass, eyeglasses, wine bottle]
    rotation: free
- id: novel-10
  scene: office and playroom
  held: hammer
  objects: [tablet, digital camera, smartwatch, game controller, fish bowl, terrarium, carton of eggs, little girl, kitten, shoe box, metal shelf, hardcover book]
  expected:
    relations: [[tablet, above], [digital camera, above], [smartwatch, above], [game controller, above], [fish bowl, above], [terrarium, above], [carton of eggs, above], [little girl, above], [kitten, above]]
    caution: [tablet, digital camera, smartwatch, game controller, fish bowl, terrarium, carton of eggs, little girl, kitten]
    rotation: free
- id: novel-11
  scene: kitchen and laundry
  held: hot pan
  objects: [dish towel, plastic cutting board, tupperware, cling film, cookbook, bread bag, chef, kitten, laundry bag, apron, cast iron skillet, marble countertop, glass jar, stainless steel pot]
  expected:
    relations: [[dish towel, around], [plastic cutting board, around], [tupperware, around], [cling film, around], [cookbook, around], [bread bag, around], [chef, around], [kitten, around], [laundry bag, around], [apron, around]]
    caution: [chef, kitten]
    rotation: free
- id: novel-12
  scene: kitchen and living room
  held: spray can
  objects: [electric stove, induction cooktop, hot plate, oil heater, electric heater, lit oil lamp, countertop microwave, pop-up toaster, floor lamp, bookcase, recliner, window blinds]
  expected:
    relations: [[electric stove, 'on'], [electric stove, around], [induction cooktop, 'on'], [induction cooktop, around], [hot plate, 'on'], [hot plate, around], [oil heater, in_front_of], [oil heater, around], [electric heater, in_front_of], [electric heater, around], [lit oil lamp, above], [lit oil lamp, around], [countertop microwave, inside], [pop-up toaster, inside]]
    caution: [electric stove, induction cooktop, hot plate, oil heater, electric heater, lit oil lamp]
    rotation: free
