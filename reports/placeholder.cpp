// keeps the reports library non-empty until its first source lands; delete then
