# a stand-in scene file (validate only checks that it is readable)
spheres: 1
