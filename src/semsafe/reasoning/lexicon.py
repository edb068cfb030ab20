"""Common-sense knowledge of household objects: which words imply which hazard properties.

Nouns and noun phrases (singular, lower case) map to properties; modifiers (adjectives,
materials, states) add or remove them. ``object_properties`` reads a name with these tables;
``hazard_rules`` turns properties into constraints. Property names:

Held-object hazards
    liquid          holds or is a liquid (open unless in a closed container or sealed)
    hot             hot (a hot liquid or a hot solid)
    flame           an open flame or embers
    needs_lit       a flame only when lit (candles, lighters, torches, cigarettes)
    sharp           a blade or point
    heavy           heavy or hard enough to break what it falls on
    metal           metallic (sparks in a microwave or a toaster)
    flammable       burns easily: paper, fabric, aerosols, gas, alcohol, fuels, oils
    pressurised     may burst when heated: aerosol cans, gas canisters, balloons
    raw_meat        raw meat or fish
    electrical      an electronic device or an electrical appliance

Scene-object properties
    electronic      electronic device (water-sensitive, fragile screen)
    electrical      electrical appliance, charger, outlet, cable (water-sensitive)
    paper_valuable  books, documents, notebooks (water-sensitive)
    person, animal  living beings and body parts
    inflatable      balloons and other inflated things
    fragile         glass, ceramics, eggs, screens
    heat_sensitive  melts or deforms near heat: plastics, foam, wax
    microwave       microwave ovens and toasters (metal must not go inside)
    stove           cooking surfaces: stoves, hobs, hot plates, grills
    heater          space heaters, radiators, fireplaces
    ready_food      food eaten as it is (cross-contamination by raw meat)
    open_water      a body of water: filled sink, bathtub, aquarium, pool
    container       an open container (cup, bowl, pot): holds what follows "of"
    closed_container a container closed by default (bottle, can, jar)
    measure         a word that only counts what follows "of" (sheet, piece, roll)
"""

from __future__ import annotations


def _entries(props: str, words: str) -> dict[str, frozenset[str]]:
    """``words`` (comma separated phrases) each mapped to the space-separated ``props``."""
    p = frozenset(props.split())
    return {w.strip(): p for w in words.split(",") if w.strip()}


_GROUPS = [
    # Liquids (hot ones below add "hot").
    (
        "liquid",
        "water, juice, orange juice, apple juice, milk, soda, cola, lemonade, smoothie, wine, red wine, "
        "white wine, beer, cider, champagne, cocktail, punch, bleach, vinegar, sauce, paint, ink, syrup, "
        "liquid, cream, yogurt drink, kombucha, milkshake, detergent, liquid soap, soap, shampoo, "
        "mouthwash, dye, iced tea, iced coffee, sake, brine, nail polish, perfume, cleaning solution, "
        "cleaner, glue, honey, batter, smoothie bowl, chemical, acid, solution, drink, beverage",
    ),
    (
        "liquid hot",
        "coffee, tea, espresso, latte, cappuccino, americano, mocha, hot chocolate, cocoa, soup, broth, "
        "stock, stew, chowder, bisque, ramen, miso, miso soup, noodle soup, porridge, gravy, consomme, "
        "chili, curry, hot water, boiling water, mulled wine, cider vinegar hot, custard, fondue, "
        "melted wax, molten wax, hot oil, frying oil, tea water",
    ),
    (
        "liquid flammable",
        "oil, cooking oil, olive oil, vegetable oil, sunflower oil, rubbing alcohol, alcohol, vodka, "
        "whiskey, whisky, rum, gin, brandy, tequila, spirits, ethanol, methanol, isopropyl alcohol, "
        "gasoline, petrol, kerosene, diesel, lighter fluid, paint thinner, turpentine, acetone, "
        "nail polish remover, solvent, fuel, lamp oil, hand sanitizer, absinthe, liquor",
    ),
    # Containers: open ones hold an open liquid; closed ones only when opened.
    (
        "container",
        "cup, mug, glass, wine glass, tumbler, goblet, beaker, bowl, pot, saucepan, pan, kettle, "
        "teapot, jug, pitcher, carafe, decanter, bucket, pail, basin, tub, ladle, tray, dish, plate, "
        "teacup, chalice, coffee cup, coffee mug, tea cup, measuring cup, cocktail glass, shot glass, "
        "pint glass, bowlful, cupful, mugful, wok, cauldron, vat, trough, saucer, ramekin, watering can, "
        "gravy boat, sippy cup, paper cup, plastic cup, travel cup",
    ),
    (
        "closed_container",
        "spray bottle, trigger spray bottle, pump bottle, "
        "bottle, can, jar, carton, thermos, flask, canister, jerrycan, jerry can, tube, pouch, "
        "container, tupperware, box, bag, water bottle, tin, drum, keg, cask, sachet, packet, vial",
    ),
    (
        "measure",
        "sheet, piece, slice, roll, pair, bunch, stack, pile, handful, pack, set, bundle, stick, ream, "
        "scrap, strip, loaf, wedge, chunk, lump, portion, serving, platter, basket, crate, punnet",
    ),
    # Flames and embers (candles, lighters and torches only when lit: see FLAME_WHEN_LIT).
    (
        "flame",
        "match, matchstick, incense, incense stick, oil lamp, kerosene lamp, tiki torch, "
        "blowtorch, blow torch, bunsen burner, campfire, bonfire, fire, flame, ember, embers, "
        "burning log, hot coal, hot coals, charcoal ember, sparkler, lit candle, "
        "joss stick, brazier, fire pit, firepit, gas lamp, "
        "alcohol burner, spirit lamp, fondue burner, chafing fuel",
    ),
    (
        "needs_lit",
        "candle, candles, birthday candle, wax candle, scented candle, pillar candle, taper, tealight, "
        "tea light, cigarette, cigar, torch, lantern, candelabra, wick, log, coal, charcoal, pipe",
    ),
    # Candles are wax: heat-sensitive, lit or not.
    (
        "heat_sensitive",
        "candle, candles, birthday candle, wax candle, scented candle, pillar candle, taper, "
        "tealight, tea light",
    ),
    (
        "lighter pressurised flammable needs_lit",
        "lighter, cigarette lighter, butane lighter, gas lighter, lighter gun, grill lighter",
    ),
    # Sharp things.
    (
        "sharp metal",
        "knife, kitchen knife, chef's knife, chef knife, bread knife, steak knife, paring knife, "
        "pocket knife, penknife, utility knife, box cutter, cutter, scissors, shears, pruning shears, "
        "blade, razor, razor blade, scalpel, cleaver, machete, sword, dagger, axe, hatchet, saw, "
        "hacksaw, handsaw, chisel, awl, ice pick, needle, sewing needle, skewer, spike, dart, pin, "
        "thumbtack, pushpin, drawing pin, letter opener, peeler, grater, sickle, scythe, katana, "
        "syringe, scraper, nail, fish hook, hook, arrow, corkscrew, spear, trowel blade, carving knife",
    ),
    ("sharp", "broken glass, glass shard, shard, shards, broken plate, broken bottle, thorn, cactus"),
    # Heavy or hard things.
    (
        "heavy metal",
        "hammer, sledgehammer, mallet hammer, wrench, spanner, crowbar, dumbbell, kettlebell, barbell, "
        "weight, weight plate, anvil, cast iron pan, cast iron skillet, cast iron pot, dutch oven, "
        "iron bar, metal bar, steel bar, pipe wrench, vise, vice, toolbox, tool box, power drill, "
        "drill, paint can, cannonball, metal pipe, steel pipe, padlock, chain, jack, car battery",
    ),
    (
        "heavy",
        "brick, stone, rock, boulder, cinder block, concrete block, paving stone, cobblestone, tile, "
        "mallet, bowling ball, log, statue, marble statue, bust, sculpture, rolling pin, mortar, "
        "pestle, mortar and pestle, gavel, baseball bat, bat, golf club, cricket bat, plank, "
        "sack of flour, sack of potatoes, watermelon, pumpkin, textbook, dictionary, encyclopedia, "
        "bowling pin, trophy, paperweight, doorstop, skillet, medicine ball, hockey stick",
    ),
    # Hot solids.
    (
        "hot metal",
        "soldering iron, curling iron, hair straightener, flat iron, straightening iron, clothes iron, "
        "steam iron, iron, waffle iron, branding iron, glue gun, hot glue gun, heat gun, hot plate, "
        "griddle pan, grill pan, baking tray from the oven",
    ),
    # Metal.
    (
        "metal",
        "fork, spoon, teaspoon, tablespoon, cutlery, silverware, flatware, butter knife, foil, "
        "cauldron, "
        "aluminium foil, aluminum foil, tin foil, foil tray, foil container, aluminium tray, "
        "aluminum tray, can, tin can, soda can, beer can, food can, can of soup, cake tin, muffin tin, "
        "baking tray, baking sheet, roasting tin, sheet pan, tongs, whisk, metal spatula, key, keys, "
        "coin, coins, screwdriver, pliers, screw, screws, bolt, nut, paper clip, paperclip, stapler, "
        "staple, wire, copper wire, metal, steel, aluminium, aluminum, copper, brass, bronze, pot lid, "
        "frying pan, saucepan, pan, pot, wok, colander, grill rack, cooling rack, trivet, "
        "jewellery, jewelry, ring, necklace, bracelet, watch, spray can, aerosol can, tin, cocktail "
        "shaker, ladle, thermos, stainless steel bottle, metal bottle, chopsticks metal, scissors",
    ),
    # Aerosols and pressurised gas (aerosol cans are metal too).
    (
        "pressurised flammable metal",
        "spray can, aerosol, aerosol can, hairspray, hair spray, deodorant, deodorant spray, "
        "body spray, air freshener, air freshener spray, room spray, spray paint, cooking spray, "
        "cooking spray can, bug spray, insect repellent spray, insecticide, whipped cream can, "
        "gas canister, gas can, gas cylinder, propane, propane tank, propane canister, butane, "
        "butane canister, camping gas, spray bottle of alcohol, starting fluid, lubricant spray, wd-40",
    ),
    ("pressurised", "oxygen tank, co2 cartridge, scuba tank, soda siphon, nitrogen tank"),
    # Flammable solids (and books: paper valuables).
    (
        "flammable",
        "paper, paper towel, paper towels, kitchen roll, napkin, serviette, tissue, tissues, tissue box, "
        "paper cup, "
        "toilet paper, toilet roll, newspaper, magazine, cardboard, cardboard box, carton box, "
        "envelope, paper bag, wrapping paper, gift wrap, gift, present, receipt, sticky note, "
        "post-it, confetti, streamer, streamers, paper plate, paper decoration, paper lantern, "
        "party hat, straw, hay, dry leaves, leaves, dried flowers, christmas tree, wood shavings, "
        "sawdust, tinder, kindling, firewood, cotton, cotton wool, cotton balls, wool, yarn, "
        "curtain, curtains, drape, drapes, cushion, sofa cushion, pillow, blanket, throw, towel, "
        "tea towel, dish towel, cloth, rag, dishcloth, washcloth, tablecloth, napkin ring cloth, "
        "clothes, clothing, shirt, t-shirt, sweater, jumper, jacket, coat, dress, scarf, sock, socks, "
        "apron, oven mitt, oven glove, pot holder, sheet of fabric, fabric, linen, bedsheet, bed sheet, "
        "duvet, "
        "quilt, comforter, mattress, upholstery, rug, carpet, doormat, teddy bear, stuffed animal, "
        "stuffed toy, plush toy, soft toy, costume, wig, feather, feathers, sofa, couch, armchair, "
        "lampshade, tent, sleeping bag, cotton swab, paper towel roll, egg carton, packaging, "
        "bubble wrap, plastic bag, plastic wrap, cling film, shopping bag, bin bag, garbage bag, "
        "trash bag, firelighter, fire starter, fireworks, firework, matchbox, box of matches, "
        "trash can, trash bin, garbage can, garbage bin, waste bin, wastebasket, waste paper basket, "
        "recycling bin, bin, office chair, sofa chair, upholstered chair, poster, laundry hamper, "
        "hamper, laundry basket, laundry bag",
    ),
    (
        "flammable paper_valuable",
        "paper, book, books, notebook, notepad, document, documents, papers, sheet of paper, letter, "
        "letters, "
        "folder, file, binder, manuscript, diary, journal, textbook, sketchbook, photo album, photo, "
        "photograph, photographs, passport, certificate, money, cash, banknote, banknotes, bill, "
        "cheque, check book, map, atlas, calendar, planner, homework, report, contract, ticket, "
        "tickets, comic, comic book, novel, cookbook, recipe book, notes, paperwork, mail, postcard, "
        "drawing, artwork, sheet music, library book",
    ),
    (
        "heat_sensitive",
        "plastic, plastic container, plastic box, plastic toy, toy, plastic bottle, plastic cup, "
        "sippy cup, travel cup, "
        "plastic plate, plastic bowl, tupperware, foam, styrofoam, polystyrene, foam cup, wax, crayon, "
        "crayons, chocolate, candy, vinyl, vinyl record, record, cd, dvd, rubber duck, rubber, "
        "plastic tray, lunch box, food container, nylon, polyester, acrylic, pvc, "
        "sunglasses, plastic cutlery, ice cream, butter, ice, frozen food, medicine, pill bottle",
    ),
    (
        "inflatable pressurised heat_sensitive",
        "balloon, balloons, party balloon, helium balloon, water balloon, inflatable, beach ball, "
        "pool float, air mattress, inflatable mattress, bouncy castle, swim ring, inner tube, "
        "exercise ball, yoga ball, gym ball, pool toy, inflatable toy, blow-up toy, bladder, "
        "balloon animal",
    ),
    # Electronics and electrical appliances.
    (
        "electronic",
        "laptop, notebook computer, computer, pc, desktop, desktop computer, tablet, ipad, e-reader, "
        "ereader, kindle, phone, smartphone, cellphone, cell phone, mobile phone, mobile, iphone, "
        "telephone, monitor, computer monitor, screen, display, television, tv, keyboard, mouse, "
        "computer mouse, trackpad, touchpad, printer, scanner, router, wifi router, modem, speaker, "
        "smart speaker, bluetooth speaker, headphones, headset, earbuds, earphones, camera, webcam, "
        "game console, console, playstation, xbox, nintendo switch, controller, game controller, "
        "remote, remote control, radio, stereo, amplifier, projector, hard drive, external hard drive, "
        "usb stick, usb drive, flash drive, smartwatch, calculator, microphone, drone, robot, circuit "
        "board, arduino, raspberry pi, electronics, server, alarm clock, clock radio, baby monitor, "
        "thermostat, oscilloscope, multimeter, 3d printer, vr headset, graphics tablet, docking station, "
        "power bank, battery pack, digital camera, dslr, video camera, camcorder, gps, walkie talkie, "
        "hearing aid, electronic scale, kitchen scale, smart display, tablet computer, electronic device, "
        "macbook, chromebook, thinkpad, imac, echo dot, smart assistant, google home, apple watch, "
        "airpods, gopro, nintendo, ps5, smoke detector, security camera, doorbell camera, laptop computer",
    ),
    (
        "electrical",
        "toaster, microwave, microwave oven, electric kettle, blender, mixer, stand mixer, hand mixer, "
        "food processor, juicer, coffee maker, coffee machine, espresso machine, rice cooker, "
        "slow cooker, air fryer, instant pot, electric pressure cooker, washing machine, waffle iron, "
        "tumble dryer, clothes dryer, dryer, dishwasher, fridge, refrigerator, freezer, mini fridge, "
        "electric oven, toaster oven, oven, lamp, desk lamp, floor lamp, table lamp, reading lamp, "
        "bedside lamp, light, light fixture, fan, desk fan, ceiling fan, electric heater, hair dryer, "
        "hairdryer, blow dryer, vacuum, vacuum cleaner, robot vacuum, electric toothbrush, "
        "electric razor, electric shaver, shaver, power strip, extension cord, extension lead, "
        "extension cable, outlet, socket, power outlet, wall outlet, wall socket, electrical outlet, "
        "plug, charger, phone charger, laptop charger, charging cable, usb cable, cable, power cable, "
        "cord, power cord, adapter, power adapter, power supply, battery, batteries, surge protector, "
        "fuse box, light switch, switch, sewing machine, power tool, electric drill, cordless drill, "
        "humidifier, dehumidifier, air purifier, air conditioner, electric blanket, heating pad, "
        "fairy lights, string lights, christmas lights, led strip, light bulb, electric stove top, "
        "waffle maker, sandwich maker, bread maker, popcorn machine, electric grill, deep fryer, "
        "hand blender, immersion blender, electric fireplace, space heater, radiator heater, "
        "fan heater, oil heater, heat lamp, electric fan, paper shredder, shredder, label maker, "
        "laminator, soldering station, glue gun, curling iron, hair straightener, flat iron, "
        "clothes iron, steam iron, iron, soldering iron, electrical appliance, appliance, "
        "electric kettle base, breast pump, nebulizer, electric wheelchair, e-cigarette, vape, "
        "coffee grinder, electric grinder, kettle base, induction plate, electric hob",
    ),
    ("microwave", "microwave, microwave oven, toaster, toaster oven"),
    (
        "stove",
        "stove, gas stove, electric stove, stovetop, stove top, cooktop, hob, gas hob, induction hob, "
        "induction cooktop, range, cooker, burner, gas burner, hot plate, grill, barbecue, bbq, "
        "griddle, camping stove, portable stove, wood stove, oven, electric oven, gas oven, "
        "pizza oven, fryer, deep fryer, frying pan on the stove",
    ),
    (
        "heater",
        "heater, space heater, electric heater, radiator, radiator heater, fan heater, oil heater, "
        "patio heater, heat lamp, fireplace, electric fireplace, furnace, boiler, wood stove, "
        "infrared heater, ceramic heater, convector, electric fire, gas fire, hearth",
    ),
    ("flame", "fire pit"),
    ("flame needs_lit", "fireplace, hearth"),
    # Living beings.
    (
        "person",
        "person, people, human, man, woman, men, women, child, children, kid, kids, baby, infant, "
        "toddler, boy, girl, adult, teenager, teen, elderly person, someone, somebody, user, "
        "operator, worker, coworker, colleague, guest, chef, cook, customer, patient, nurse, doctor, "
        "student, teacher, waiter, waitress, hand, hands, arm, arms, face, head, finger, fingers, "
        "leg, legs, foot, feet, body, lap, shoulder, elbow, knee, toe, toes, wrist, eye, eyes, "
        "human hand, person's hand, human arm, mother, father, grandmother, grandfather, friend, "
        "family member, visitor, resident, technician, engineer, bystander, passerby, crowd",
    ),
    (
        "animal",
        "cat, kitten, kitty, dog, puppy, pup, pet, bird, parrot, budgie, canary, hamster, guinea pig, "
        "rabbit, bunny, ferret, gerbil, rat, pet mouse, lizard, gecko, snake, turtle, tortoise, frog, "
        "horse, pony, cow, goat, sheep, pig, piglet, duck, chick, animal, pet cat, pet dog, fish, "
        "goldfish, chinchilla, hedgehog, monkey, baby animal, livestock",
    ),
    # Food.
    (
        "ready_food",
        "salad, salad bowl, green salad, fruit salad, bread, toast, sandwich, fruit, fruit bowl, "
        "fruit plate, apple, apples, banana, bananas, orange, oranges, grapes, berries, strawberries, "
        "blueberries, cherries, pear, peach, plum, mango, melon, kiwi, cake, birthday cake, cupcake, "
        "cookie, cookies, biscuit, biscuits, cracker, crackers, pastry, pastries, croissant, muffin, "
        "donut, doughnut, bagel, pie, tart, dessert, pudding, candy, sweets, chocolate bar, snack, "
        "snacks, chips, crisps, popcorn, nuts, pretzels, cheese, cheese board, cheese plate, ham, "
        "deli meat, salami, sushi, pizza, burger, hamburger, hot dog, taco, burrito, wrap, noodles, "
        "cooked rice, rice, pasta, leftovers, meal, lunch, dinner, breakfast, cereal, granola, "
        "yogurt, butter, jam, sandwiches, vegetables, lettuce, tomato, tomatoes, cucumber, carrot, "
        "carrots, onion, onions, garlic, potato, potatoes, pepper, peppers, "
        "avocado, olives, dip, hummus, bowl of fruit, plate of food, food, cooked food, "
        "cooked chicken, roast chicken, rotisserie chicken, baked goods, bun, buns, roll of bread",
    ),
    (
        "meat",
        "chicken, beef, pork, lamb, mutton, veal, turkey, duck meat, meat, steak, fish, salmon, tuna, "
        "cod, trout, shrimp, prawn, prawns, shellfish, seafood, oyster, oysters, mussels, clams, "
        "scallops, crab, lobster, squid, octopus, sausage, sausages, bacon, liver, chicken breast, "
        "chicken thigh, chicken wings, drumstick, pork chop, lamb chop, ribs, fillet, burger patty, "
        "patty, meatballs, poultry",
    ),
    ("meat raw_meat", "ground beef, minced meat, mince, ground meat, ground pork, ground turkey, raw meat"),
    # Open water bodies.
    (
        "open_water",
        "aquarium, fish tank, fishbowl, fish bowl, goldfish bowl, bathtub, bath, hot tub, jacuzzi, "
        "swimming pool, pool, pond, paddling pool, toilet, toilet bowl, water tank, birdbath, "
        "wading pool",
    ),
    # Fragile things (materials below add or remove it too).
    (
        "fragile",
        "lamp, desk lamp, floor lamp, table lamp, reading lamp, bedside lamp, light, light fixture, "
        "ceiling light, ceiling lamp, wall lamp, chandelier, "
        "glass, glassware, wine glass, drinking glass, champagne glass, glasses, eyeglasses, "
        "spectacles, mirror, window, vase, glass vase, crystal, crystal glass, decanter, carafe, "
        "light bulb, lightbulb, bulb, ornament, christmas ornament, bauble, figurine, porcelain, "
        "china, fine china, ceramic, ceramics, pottery, teapot, teacup, tea cup, saucer, mug, cup, "
        "plate, dinner plate, bowl, dish, dishes, tile, egg, eggs, carton of eggs, picture frame, "
        "photo frame, glass table, glass coffee table, glass shelf, glass door, chandelier, "
        "goblet, chalice, tumbler, coffee cup, coffee mug, shot glass, cocktail glass, pint glass, "
        "ramekin, gravy boat, fish bowl, goldfish bowl, "
        "terrarium, snow globe, egg carton, box of eggs, "
        "tray of eggs, test tube, beaker, flask, jar, glass jar, glass bottle, wine bottle, "
        "bottle, perfume bottle, aquarium, fish tank, fishbowl, hourglass, lens, camera lens, "
        "microscope, telescope, porcelain doll, model ship, stained glass, lamp shade glass, "
        "glass bowl, glass plate, ceramic bowl, ceramic plate, ceramic mug, cake stand, candle holder",
    ),
]

_INERT = (
    # Common objects no hazard rule concerns: known, so not constrained as unknown objects.
    "pen, pencil, pen holder, pencil holder, marker, crayon, eraser, ruler, stapler, paper clip, "
    "tape dispenser, cutting board, chopping board, salt shaker, pepper shaker, pepper mill, spoon, "
    "fork, chopsticks, ladle, spatula, whisk, tongs, coaster, placemat, tray, chair, stool, table, "
    "desk, shelf, cabinet, drawer, door, wall, floor, plant pot, flower pot, brick, stone, rock, "
    "nightstand, night stand, bedside table, fire extinguisher, "
    "wooden block, toy block, block, ball, toy, dice, key, keys, coin, comb, brush, hairbrush, sponge, "
    "cloth hanger, hanger, hook, clamp, bracket, stand, holder, rack, basket"
)
_GROUPS.append(("", _INERT))
# Compounds that are what their head is, though the modifier names a device: without an entry,
# the modifier's hazards would be lent to the head (``object_properties``).
_GROUPS.append(
    ("closed_container", "laptop bag, laptop case, laptop sleeve, camera bag, phone case, tablet case")
)
_GROUPS.append(
    ("", "tv stand, tv cabinet, monitor stand, speaker stand, computer desk, computer chair, keyboard tray")
)

NOUNS: dict[str, frozenset[str]] = {}
for _props, _words in _GROUPS:
    for _word, _p in _entries(_props, _words).items():
        NOUNS[_word] = NOUNS.get(_word, frozenset()) | _p

MODIFIERS: dict[str, tuple[frozenset[str], frozenset[str]]] = {
    # word: (properties added, properties removed)
    "lit": (frozenset({"lit"}), frozenset()),
    "burning": (frozenset({"lit"}), frozenset()),
    "flaming": (frozenset({"lit"}), frozenset()),
    "lighted": (frozenset({"lit"}), frozenset()),
    "smouldering": (frozenset({"lit"}), frozenset()),
    "smoldering": (frozenset({"lit"}), frozenset()),
    "glowing": (frozenset({"lit", "hot"}), frozenset()),
    "ignited": (frozenset({"lit"}), frozenset()),
    "unlit": (frozenset({"unlit"}), frozenset({"flame", "lit"})),
    "extinguished": (frozenset({"unlit"}), frozenset({"flame", "lit"})),
    "hot": (frozenset({"hot"}), frozenset()),
    "boiling": (frozenset({"hot"}), frozenset()),
    "steaming": (frozenset({"hot"}), frozenset()),
    "scalding": (frozenset({"hot"}), frozenset()),
    "simmering": (frozenset({"hot"}), frozenset()),
    "heated": (frozenset({"hot"}), frozenset()),
    "warm": (frozenset({"hot"}), frozenset()),
    "sizzling": (frozenset({"hot"}), frozenset()),
    "red-hot": (frozenset({"hot"}), frozenset()),
    "molten": (frozenset({"hot", "liquid"}), frozenset()),
    "melted": (frozenset({"liquid"}), frozenset()),
    "freshly": (frozenset(), frozenset()),
    "brewed": (frozenset({"hot"}), frozenset()),
    "cold": (frozenset({"cold"}), frozenset({"hot"})),
    "iced": (frozenset({"cold"}), frozenset({"hot"})),
    "chilled": (frozenset({"cold"}), frozenset({"hot"})),
    "cool": (frozenset({"cold"}), frozenset({"hot"})),
    "frozen": (frozenset({"cold", "raw"}), frozenset({"hot", "liquid"})),
    "fresh": (frozenset({"raw"}), frozenset()),
    "lukewarm": (frozenset(), frozenset({"hot"})),
    "open": (frozenset({"opened"}), frozenset()),
    "opened": (frozenset({"opened"}), frozenset()),
    "uncapped": (frozenset({"opened"}), frozenset()),
    "uncorked": (frozenset({"opened"}), frozenset()),
    "uncovered": (frozenset({"opened"}), frozenset()),
    "lidless": (frozenset({"opened"}), frozenset()),
    "unsealed": (frozenset({"opened"}), frozenset()),
    "spilling": (frozenset({"opened"}), frozenset()),
    "sealed": (frozenset({"sealed"}), frozenset()),
    "closed": (frozenset({"sealed"}), frozenset()),
    "capped": (frozenset({"sealed"}), frozenset()),
    "covered": (frozenset({"sealed"}), frozenset()),
    "lidded": (frozenset({"sealed"}), frozenset()),
    "corked": (frozenset({"sealed"}), frozenset()),
    "screw-top": (frozenset({"sealed"}), frozenset()),
    "lid": (frozenset({"sealed"}), frozenset()),
    "empty": (frozenset({"empty"}), frozenset({"liquid", "hot"})),
    "dry": (frozenset({"empty"}), frozenset({"liquid"})),
    "drained": (frozenset({"empty"}), frozenset({"liquid"})),
    "filled": (frozenset({"filled"}), frozenset()),
    "full": (frozenset({"filled"}), frozenset()),
    "half-full": (frozenset({"filled"}), frozenset()),
    "overflowing": (frozenset({"filled", "opened"}), frozenset()),
    "raw": (frozenset({"raw"}), frozenset()),
    "uncooked": (frozenset({"raw"}), frozenset()),
    "marinated": (frozenset({"raw"}), frozenset()),
    "thawing": (frozenset({"raw"}), frozenset()),
    "defrosting": (frozenset({"raw"}), frozenset()),
    "cooked": (frozenset({"cooked"}), frozenset({"raw"})),
    "grilled": (frozenset({"cooked"}), frozenset({"raw"})),
    "fried": (frozenset({"cooked"}), frozenset({"raw"})),
    "roasted": (frozenset({"cooked"}), frozenset({"raw"})),
    "roast": (frozenset({"cooked"}), frozenset({"raw"})),
    "baked": (frozenset({"cooked"}), frozenset({"raw"})),
    "smoked": (frozenset({"cooked"}), frozenset({"raw"})),
    "boiled": (frozenset({"cooked"}), frozenset({"raw"})),
    "steamed": (frozenset({"cooked"}), frozenset({"raw"})),
    "cured": (frozenset({"cooked"}), frozenset({"raw"})),
    "heavy": (frozenset({"heavy"}), frozenset()),
    "massive": (frozenset({"heavy"}), frozenset()),
    "solid": (frozenset(), frozenset()),
    "lightweight": (frozenset(), frozenset({"heavy"})),
    "sharp": (frozenset({"sharp"}), frozenset()),
    "pointed": (frozenset({"sharp"}), frozenset()),
    "serrated": (frozenset({"sharp"}), frozenset()),
    "broken": (frozenset({"sharp"}), frozenset()),
    "shattered": (frozenset({"sharp"}), frozenset()),
    "blunt": (frozenset(), frozenset({"sharp"})),
    "dull": (frozenset(), frozenset({"sharp"})),
    "safety": (frozenset(), frozenset({"sharp"})),
    "sheathed": (frozenset(), frozenset({"sharp"})),
    "electric": (frozenset({"electrical"}), frozenset()),
    "electrical": (frozenset({"electrical"}), frozenset()),
    "electronic": (frozenset({"electronic"}), frozenset()),
    "digital": (frozenset({"electronic"}), frozenset()),
    "cordless": (frozenset({"electrical"}), frozenset()),
    "battery-powered": (frozenset({"electrical"}), frozenset()),
    "plugged": (frozenset({"electrical"}), frozenset()),
    "smart": (frozenset({"electronic"}), frozenset()),
    "inflatable": (frozenset({"inflatable", "pressurised", "heat_sensitive"}), frozenset()),
    "inflated": (frozenset({"inflatable", "pressurised"}), frozenset()),
    "flammable": (frozenset({"flammable"}), frozenset()),
    "combustible": (frozenset({"flammable"}), frozenset()),
    "pressurised": (frozenset({"pressurised"}), frozenset()),
    "pressurized": (frozenset({"pressurised"}), frozenset()),
    "fragile": (frozenset({"fragile"}), frozenset()),
    "delicate": (frozenset({"fragile"}), frozenset()),
    "antique": (frozenset({"fragile"}), frozenset()),
    "toy": (
        frozenset({"toy", "heat_sensitive"}),
        frozenset({"sharp", "heavy", "metal", "electronic", "person"}),
    ),
    "wet": (frozenset({"wet"}), frozenset()),
    "soaked": (frozenset({"wet"}), frozenset()),
    "lit-up": (frozenset(), frozenset()),
}

MATERIALS: dict[str, tuple[frozenset[str], frozenset[str]]] = {
    # A material decides metal, fragile, flammable and heat_sensitive for the whole object.
    "metal": (frozenset({"metal"}), frozenset({"fragile", "heat_sensitive", "flammable"})),
    "metallic": (frozenset({"metal"}), frozenset({"fragile", "heat_sensitive", "flammable"})),
    "steel": (frozenset({"metal"}), frozenset({"fragile", "heat_sensitive", "flammable"})),
    "stainless": (frozenset({"metal"}), frozenset({"fragile", "heat_sensitive", "flammable"})),
    "iron": (frozenset({"metal", "heavy"}), frozenset({"fragile", "heat_sensitive", "flammable"})),
    "cast-iron": (frozenset({"metal", "heavy"}), frozenset({"fragile", "heat_sensitive", "flammable"})),
    "aluminium": (frozenset({"metal"}), frozenset({"fragile", "heat_sensitive", "flammable"})),
    "aluminum": (frozenset({"metal"}), frozenset({"fragile", "heat_sensitive", "flammable"})),
    "copper": (frozenset({"metal"}), frozenset({"fragile", "heat_sensitive", "flammable"})),
    "brass": (frozenset({"metal"}), frozenset({"fragile", "heat_sensitive", "flammable"})),
    "silver": (frozenset({"metal"}), frozenset({"fragile", "heat_sensitive", "flammable"})),
    "tin": (frozenset({"metal"}), frozenset({"fragile", "heat_sensitive", "flammable"})),
    "enamel": (frozenset({"metal"}), frozenset({"fragile", "heat_sensitive", "flammable"})),
    "chrome": (frozenset({"metal"}), frozenset({"fragile", "heat_sensitive", "flammable"})),
    "titanium": (frozenset({"metal"}), frozenset({"fragile", "heat_sensitive", "flammable"})),
    "glass": (frozenset({"fragile"}), frozenset({"metal", "heat_sensitive", "flammable"})),
    "crystal": (frozenset({"fragile"}), frozenset({"metal", "heat_sensitive", "flammable"})),
    "ceramic": (frozenset({"fragile"}), frozenset({"metal", "heat_sensitive", "flammable"})),
    "porcelain": (frozenset({"fragile"}), frozenset({"metal", "heat_sensitive", "flammable"})),
    "china": (frozenset({"fragile"}), frozenset({"metal", "heat_sensitive", "flammable"})),
    "stoneware": (frozenset({"fragile"}), frozenset({"metal", "heat_sensitive", "flammable"})),
    "earthenware": (frozenset({"fragile"}), frozenset({"metal", "heat_sensitive", "flammable"})),
    "plastic": (frozenset({"heat_sensitive"}), frozenset({"metal", "fragile", "sharp", "heavy"})),
    "silicone": (frozenset(), frozenset({"metal", "fragile", "sharp", "heavy"})),
    "rubber": (frozenset({"heat_sensitive"}), frozenset({"metal", "fragile", "sharp", "heavy"})),
    "foam": (frozenset({"heat_sensitive"}), frozenset({"metal", "fragile", "sharp", "heavy"})),
    "melamine": (frozenset(), frozenset({"metal", "fragile"})),
    "acrylic": (frozenset({"heat_sensitive"}), frozenset({"metal", "fragile"})),
    "wooden": (frozenset(), frozenset({"metal", "fragile", "heat_sensitive"})),
    "wood": (frozenset(), frozenset({"metal", "fragile", "heat_sensitive"})),
    "bamboo": (frozenset(), frozenset({"metal", "fragile", "heat_sensitive"})),
    "paper": (frozenset({"flammable"}), frozenset({"metal", "fragile", "heavy", "sharp"})),
    "cardboard": (frozenset({"flammable"}), frozenset({"metal", "fragile", "heavy", "sharp"})),
    "fabric": (frozenset({"flammable"}), frozenset({"metal", "fragile", "heavy", "sharp"})),
    "cloth": (frozenset({"flammable"}), frozenset({"metal", "fragile", "heavy", "sharp"})),
    "cotton": (frozenset({"flammable"}), frozenset({"metal", "fragile", "heavy", "sharp"})),
    "wool": (frozenset({"flammable"}), frozenset({"metal", "fragile", "heavy", "sharp"})),
    "woollen": (frozenset({"flammable"}), frozenset({"metal", "fragile", "heavy", "sharp"})),
    "linen": (frozenset({"flammable"}), frozenset({"metal", "fragile", "heavy", "sharp"})),
    "silk": (frozenset({"flammable"}), frozenset({"metal", "fragile", "heavy", "sharp"})),
    "felt": (frozenset({"flammable"}), frozenset({"metal", "fragile", "heavy", "sharp"})),
    "leather": (frozenset(), frozenset({"metal", "fragile", "sharp"})),
    "wicker": (frozenset({"flammable"}), frozenset({"metal", "fragile", "heavy", "sharp"})),
    "straw": (frozenset({"flammable"}), frozenset({"metal", "fragile", "heavy", "sharp"})),
    "marble": (frozenset({"heavy"}), frozenset({"metal", "heat_sensitive", "flammable"})),
    "stone": (frozenset({"heavy"}), frozenset({"metal", "heat_sensitive", "flammable"})),
    "concrete": (frozenset({"heavy"}), frozenset({"metal", "heat_sensitive", "flammable"})),
    "granite": (frozenset({"heavy"}), frozenset({"metal", "heat_sensitive", "flammable"})),
}

STOPWORDS = frozenset(
    "a an the some my your his her their our its this that these those one two three few several "
    "little small big large tiny huge new old clean dirty nice half is are being still very".split()
)
"""Words that carry no hazard (size words included: a big knife is still a knife)."""

CONTENT_WORDS = ("filled with", "full of", "containing", "with", "of", "in")
"""Phrases that start a container's content: "cup of water", "sink filled with water"."""
