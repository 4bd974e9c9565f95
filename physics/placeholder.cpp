// keeps the physics library non-empty until its first source lands; delete then
