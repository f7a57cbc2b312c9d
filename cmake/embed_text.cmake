# Writes the text of INPUT as a C++ raw string literal to OUTPUT.
file(READ ${INPUT} content)
file(WRITE ${OUTPUT} "R\"ferro_embedded(${content})ferro_embedded\"\n")
