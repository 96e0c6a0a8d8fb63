** the material of the split cantilever decks
*MATERIAL, NAME=STEEL
*ELASTIC
1e5, 0.3
*DENSITY
1e-3
