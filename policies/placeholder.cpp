// keeps the policies library non-empty until its first source lands; delete then
